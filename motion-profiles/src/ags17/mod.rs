//! The AGS-17 automatic grenade launcher on the SAG-17 tripod (seed 003,
//! issue 14): the interior ballistics of its round ([`ballistics`], eq. 7
//! and Table 1, derived from the gas's energy balance), the bolt's
//! hydraulic buffer ([`buffer`], eqs. 1-3 and Table 2's oils), the
//! automatic cycle along the barrel ([`cycle`]: gas and bolt with the
//! events located) and the gun body on its tripod ([`mount`]: six DOF,
//! bilateral or unilateral feet, the gunner), coupled from one Lagrangian
//! in [`gun`]; [`model`] is the sub-stepped real-time `Model`, [`profile`]
//! its TOML, [`check`] refuses what no physics allows and [`calibrate`]
//! fits the paper's three headline figures. NOTES.md (issue 14) has the
//! derivations' corrections and the figures.

pub mod ballistics;
pub mod buffer;
pub mod calibrate;
pub mod check;
pub mod cycle;
pub mod gun;
pub mod model;
pub mod mount;
pub mod profile;
