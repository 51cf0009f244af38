//! stations: what the people around a launchsim run look at — the live
//! Foxglove view ([`foxglove_view`]) and the operator's terminal console ([`console`]). Each station runs on its own thread,
//! off the tick, behind bounded handoffs that count what they could not take.

pub mod console;
pub mod foxglove_view;
pub mod outputs;
mod scene;
