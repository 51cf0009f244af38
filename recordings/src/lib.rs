//! recordings: what leaves a run for later use. Here, the CSV export of
//! frames (`launchsim sim --csv`, `launchsim run --csv`); MCAP comes with its
//! own issue.

pub mod csv;
