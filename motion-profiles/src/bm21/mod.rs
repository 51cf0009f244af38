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
pub mod params;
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

/// Seed 001's Table I: salvo delay Ts, s, and each of the first 5 rockets'
/// firing range FR and lateral deviation LD, m (− = left), as printed; the
/// rows' Ts labels are reconstructed (the extraction misaligns them after a
/// page break: `notes/bm21-seed-reading.md` §6.6).
pub const TABLE_I: [(f64, [f64; 5], [f64; 5]); 8] = [
    (
        0.46,
        [15338.0, 15258.0, 15267.0, 15373.0, 15372.0],
        [-86.78, -92.07, -98.84, -123.64, -116.80],
    ),
    (
        0.48,
        [15338.0, 15255.0, 15259.0, 15329.0, 15368.0],
        [-86.78, -94.13, -103.73, -122.95, -122.29],
    ),
    (
        0.50,
        [15338.0, 15308.0, 15303.0, 15312.0, 15319.0],
        [-86.78, -92.98, -103.55, -99.18, -86.55],
    ),
    (
        0.52,
        [15338.0, 15306.0, 15293.0, 15186.0, 15290.0],
        [-86.78, -94.41, -102.83, -127.70, -101.04],
    ),
    (
        0.54,
        [15338.0, 15310.0, 15289.0, 15113.0, 15110.0],
        [-86.78, -96.46, -110.18, -126.06, -82.25],
    ),
    (
        0.56,
        [15338.0, 15311.0, 15289.0, 15110.0, 15097.0],
        [-86.78, -99.40, -110.03, -128.14, -80.75],
    ),
    (
        0.58,
        [15338.0, 15314.0, 15291.0, 15116.0, 15098.0],
        [-86.78, -106.77, -117.36, -113.73, -82.06],
    ),
    (
        0.60,
        [15338.0, 15319.0, 15303.0, 15262.0, 15261.0],
        [-86.78, -105.34, -109.67, -112.05, -89.00],
    ),
];
