//! The BM-21 model's parameters: Table 1 of seed 000 (vertical and
//! horizontal), the tyres, the firing force, the laying(s), the tube pack
//! and the salvo; [`Bm21Params::seed_000`] is the paper's study case with
//! the calibrated force, the profile (`super::profile`) builds the same
//! from TOML.

use rt_core::frame::STANDARD_GRAVITY_M_PER_S2;

use super::firing::FiringForce;
use super::horizontal::HorizontalParams;
use super::tyre::TyreParams;
use super::vertical::VerticalParams;

/// Tubes in the pack.
pub const TUBES: usize = 40;
/// Rockets whose force can act at once (the force lasts 0.24 s; a salvo
/// fires one every 0.5 s).
pub const MAX_ACTIVE: usize = 8;

/// Parameters of the coupled model.
#[derive(Clone, Debug, PartialEq)]
pub struct Bm21Params {
    /// Vertical model (Table 1).
    pub vertical: VerticalParams,
    /// Horizontal model (Table 1 + assumed tyres).
    pub horizontal: HorizontalParams,
    /// One rocket's firing force.
    pub force: FiringForce,
    /// Elevation φ and traverse β (β > 0 to the right), rad.
    pub elevation_rad: f64,
    /// Traverse β, rad.
    pub traverse_rad: f64,
    /// Every laying the launcher fires at, (φ, β) rad: 0 is
    /// (`elevation_rad`, `traverse_rad`), the others the profile programs'
    /// ([`crate::program::layings`]).
    pub layings: Vec<(f64, f64)>,
    /// Rocket mass at launch, kg (public 9M22U data: about 66.6 kg).
    pub rocket_mass_kg: f64,
    /// Where each tube's force acts, from the body's CG (x fwd, y left,
    /// z up), m. Tube 1: Table 1's (−c, −e, d); the others assumed (a 4 × 10
    /// pack, 0.155 m pitch, row by row from tube 1 to the left and up).
    pub tube_points: [[f64; 3]; TUBES],
    /// Tick, ns.
    pub dt_ns: u64,
    /// RK4 sub-steps per tick (0.5 ms each at 1 kHz).
    pub substeps: u32,
    /// Firing order: the tube (0-based) of the n-th round.
    pub order: [usize; TUBES],
    /// Rounds loaded (the first `rounds` entries of `order`).
    pub rounds: usize,
    /// Tube length from the force point to the muzzle, m (assumed 3.0 m:
    /// the rocket's travel in the tube, [`super::flight::RocketParams`]).
    pub tube_length_m: f64,
}

/// The 4 × 10 pack's force points: tube 1 at `tube1`, the others `pitch`
/// apart, row by row to the left (+y) and upwards (+z) (assumed layout).
pub fn pack_points(tube1: [f64; 3], pitch: f64) -> [[f64; 3]; TUBES] {
    std::array::from_fn(|k| {
        let (row, col) = ((k / 10) as f64, (k % 10) as f64);
        [tube1[0], tube1[1] + pitch * col, tube1[2] + pitch * row]
    })
}

impl Bm21Params {
    /// Table 1 of seed 000, φ = 25°, β = 30° (the paper's studies), the
    /// force calibrated on this model (`tests/bm21_calibration.rs`; the
    /// bundled profile has the same numbers), at tick `dt_ns`.
    pub fn seed_000(dt_ns: u64) -> Self {
        let v = VerticalParams::table_1();
        let tube_points = pack_points([-2.18, -0.715, 1.255], 0.155);
        Self {
            horizontal: HorizontalParams::from_table_1(
                &v,
                STANDARD_GRAVITY_M_PER_S2,
                TyreParams::default(),
            ),
            vertical: v,
            force: FiringForce {
                f_k_n: 8000.0,
                t_k_s: 0.025,
                f_c1_n: 800.0,
                f_c2_n: 400.0,
                t_c_s: 0.121,
                f_e_n: -10886.0,
                t_e_s: 0.145,
            },
            elevation_rad: 25f64.to_radians(),
            traverse_rad: 30f64.to_radians(),
            layings: vec![(25f64.to_radians(), 30f64.to_radians())],
            rocket_mass_kg: 66.6,
            tube_points,
            dt_ns,
            substeps: ((dt_ns as f64 / 5e5).round() as u32).max(1),
            order: std::array::from_fn(|k| k),
            rounds: TUBES,
            tube_length_m: 3.0,
        }
    }

    /// The tube's direction (towards the muzzle), vehicle frame.
    pub fn tube_direction(&self) -> [f64; 3] {
        direction(self.elevation_rad, self.traverse_rad)
    }

    /// Laying `l` (φ, β), rad; laying 0 is the profile's.
    pub fn laying(&self, l: usize) -> (f64, f64) {
        match l {
            0 => (self.elevation_rad, self.traverse_rad),
            _ => self.layings[l],
        }
    }
}

/// The direction of a tube at elevation `p`, traverse `b` (towards the
/// muzzle), vehicle frame.
pub(crate) fn direction(p: f64, b: f64) -> [f64; 3] {
    [p.cos() * b.cos(), -p.cos() * b.sin(), p.sin()]
}
