//! The BM-21 multiple rocket launcher (seeds 000 and 001, issue 6): the
//! vertical 5-DOF vehicle ([`vertical`]) and the horizontal 3 DOF on Magic
//! Formula tyres with transient slip ([`horizontal`], [`tyre`]), coupled
//! through the tyre loads in [`model`] with the three-phase firing force
//! ([`firing`]) at each tube, the salvo and the per-shot update of mass,
//! inertia and centre of gravity; the 9M22U rocket's 12-state flight to
//! impact ([`flight`], seed 001 eqs. 7-8, corrected); the profile
//! ([`profile`]). Reading notes on both papers:
//! `motion-profiles/notes/bm21-seed-reading.md`; where it stands: NOTES.md.

pub mod firing;
pub mod flight;
pub mod horizontal;
pub mod model;
pub mod profile;
pub mod tyre;
pub mod vertical;

/// Seed 000's Table 2: salvo delay Ts, s, and the bounce angle θ at
/// 0.121 s after each of the first 5 shots, × 10⁻³ rad, as printed.
pub const TABLE_2: [(f64, [f64; 5]); 11] = [
    (0.40, [0.206, -0.553, 1.943, 0.997, 0.582]),
    (0.42, [0.206, -0.956, 1.367, 1.253, 0.519]),
    (0.44, [0.206, -1.374, 0.616, 1.189, 0.414]),
    (0.46, [0.206, -1.736, -0.707, 0.637, 0.296]),
    (0.48, [0.206, -2.017, -1.67, -0.606, -0.198]),
    (0.50, [0.206, -2.201, -2.574, -1.971, -1.426]),
    (0.52, [0.206, -2.284, -3.253, -3.536, -2.996]),
    (0.54, [0.206, -2.249, -3.591, -4.285, -4.492]),
    (0.56, [0.206, -2.114, -3.533, -4.524, -5.101]),
    (0.58, [0.206, -1.876, -3.096, -3.972, -4.473]),
    (0.60, [0.206, -1.558, -2.344, -2.758, -2.816]),
];
