//! The AGS-17 automatic grenade launcher on the SAG-17 tripod (seed 003,
//! issue 14), being built: so far the interior ballistics of its round
//! ([`ballistics`], eq. 7 and Table 1, derived from the gas's energy
//! balance), the bolt's hydraulic buffer ([`buffer`], eqs. 1-3 and
//! Table 2's oils) and the automatic cycle along the barrel ([`cycle`]:
//! gas and bolt with the events located) and the gun body on its tripod
//! ([`mount`]: six DOF, bilateral or unilateral feet, the gunner), coupled
//! from one Lagrangian in [`gun`]; [`check`] refuses what no physics
//! allows. Not yet a model or a profile: NOTES.md (issue 14) says
//! where it stands.

pub mod ballistics;
pub mod buffer;
pub mod calibrate;
pub mod check;
pub mod cycle;
pub mod gun;
pub mod model;
pub mod mount;
pub mod profile;
