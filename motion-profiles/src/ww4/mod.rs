//! The WW-4 launcher of 70 mm unguided rockets in the ZSMU-70 module on an
//! armoured vehicle (seed 004, issue 15), being built: so far the launcher
//! in the vertical plane from one Lagrangian ([`launcher`]: platform on two
//! mounts, guide on its elastic joint, the rocket moving on it, both
//! readings of the thrust), the mounts' servos and control law
//! ([`isolation`]), the rocket's motor, detent and exit ([`rocket`]) and
//! the carrier's motion at the mounts ([`carrier`]: standing, harmonic, an
//! ISO 8608 road through a half-car). NOTES.md (issue 15) says where it
//! stands.

pub mod carrier;
pub mod flight;
pub mod isolation;
pub mod launcher;
pub mod model;
pub mod profile;
pub mod rocket;
pub mod settle;
pub mod stability;
pub mod system;
