//! The AGS-17 automatic grenade launcher on the SAG-17 tripod (seed 003,
//! issue 14), being built: so far the interior ballistics of its round
//! ([`ballistics`], eq. 7 and Table 1, derived from the gas's energy
//! balance) and the bolt's hydraulic buffer ([`buffer`], eqs. 1-3 and
//! Table 2's oils). Not yet a model or a profile: NOTES.md (issue 14) says
//! where it stands.

pub mod ballistics;
pub mod buffer;
