//! The `bm21` profile (TOML): Table 1 of seed 000, the tyres, the launcher's
//! laying and tube pack, the rocket, the firing force and the salvo
//! program. Every key is documented in `profiles/bm21.toml` with its source.

use serde::Deserialize;

use super::firing::FiringForce;
use super::horizontal::HorizontalParams;
use super::model::{Bm21Params, TUBES};
use super::tyre::TyreParams;
use super::vertical::VerticalParams;
use crate::check::{Check, ProfileError, SimSettings};
use crate::keys::{Key, Kind};
use rt_core::frame::STANDARD_GRAVITY_M_PER_S2;

/// `[vehicle]`: seed 000 Table 1.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bm21Vehicle {
    /// k1, k2, N/m.
    pub suspension_stiffness_n_m: [f64; 2],
    /// c1, c2, N·s/m.
    pub suspension_damping_n_s_m: [f64; 2],
    /// k01..k04 (rear per tyre), N/m.
    pub tyre_stiffness_n_m: [f64; 4],
    /// c01..c04, N·s/m.
    pub tyre_damping_n_s_m: [f64; 4],
    /// m1, kg.
    pub front_axle_mass_kg: f64,
    /// m_b, kg.
    pub body_mass_kg: f64,
    /// J_x1, kg·m².
    pub front_axle_roll_inertia_kg_m2: f64,
    /// J_x, kg·m².
    pub body_roll_inertia_kg_m2: f64,
    /// J_y, kg·m².
    pub body_pitch_inertia_kg_m2: f64,
    /// a, m.
    pub a_m: f64,
    /// b, m.
    pub b_m: f64,
    /// A, m.
    pub spring_half_track_m: f64,
    /// B, m.
    pub tyre_half_track_m: f64,
}

/// `[tyres]`: the low-speed tyre model's assumed parameters.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bm21Tyres {
    /// σ_κ, m.
    pub relaxation_length_long_m: f64,
    /// σ_α, m.
    pub relaxation_length_lat_m: f64,
    /// Carcass damping ratio.
    pub carcass_damping_ratio: f64,
}

/// `[launcher]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bm21Launcher {
    /// Elevation φ, degrees.
    pub elevation_deg: f64,
    /// Traverse β, degrees, positive to the right.
    pub traverse_deg: f64,
    /// Tube 1's force point from the body's CG (x fwd, y left, z up), m.
    pub tube1_point_m: [f64; 3],
    /// Tube spacing in the 4 × 10 pack, m.
    pub tube_pitch_m: f64,
}

/// `[rocket]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bm21Rocket {
    /// Mass at launch, kg.
    pub mass_kg: f64,
    /// Travel in the tube from the force point to the muzzle, m (the
    /// muzzle's lever arm and the exit speed; default 3.0, assumed).
    #[serde(default = "default_tube_travel")]
    pub tube_travel_m: f64,
}

fn default_tube_travel() -> f64 {
    3.0
}

/// `[firing]`: the three phases (see [`FiringForce`]).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bm21Firing {
    /// F_k, N.
    pub detent_force_n: f64,
    /// t_k, s.
    pub braking_time_s: f64,
    /// F_c1, N.
    pub guide_force_start_n: f64,
    /// F_c2, N.
    pub guide_force_end_n: f64,
    /// t_c, s.
    pub muzzle_exit_s: f64,
    /// F_e, N (the force is −F_e·sin(…), towards the muzzle when F_e < 0).
    pub exhaust_peak_n: f64,
    /// T_e, s.
    pub exhaust_duration_s: f64,
}

/// `[salvo]`: which tubes fire, in which order, how far apart.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bm21Salvo {
    /// Tubes 1..=40 in firing order, each at most once.
    pub tubes: Vec<u32>,
    /// Delay between shots Ts, s.
    pub delay_s: f64,
}

/// A BM-21 profile.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bm21Profile {
    /// Always `"bm21"`.
    pub model: String,
    /// One line on what the profile is.
    pub description: String,
    /// Executive settings.
    pub sim: SimSettings,
    /// Table 1.
    pub vehicle: Bm21Vehicle,
    /// Tyres.
    pub tyres: Bm21Tyres,
    /// Laying and pack.
    pub launcher: Bm21Launcher,
    /// The rocket.
    pub rocket: Bm21Rocket,
    /// The firing force.
    pub firing: Bm21Firing,
    /// The salvo (also offered as the program `salvo`).
    pub salvo: Bm21Salvo,
    /// More launch programs.
    #[serde(default, rename = "program")]
    pub programs: Vec<crate::program::ProgramSpec>,
}

/// Elevation limits of the BM-21 launcher, degrees (public data: 0° to 55°).
pub const ELEVATION_DEG: (f64, f64) = (0.0, 55.0);
/// Traverse limits, degrees, positive to the right (public data: 102° left,
/// 70° right).
pub const TRAVERSE_DEG: (f64, f64) = (-102.0, 70.0);

/// Every key of a BM-21 profile, its unit and its admissible range
/// ([`crate::keys`]). Beyond positivity, what no truck has (an integrator
/// fed 1e-9 m of relaxation length published 1e292 m/s² before it faulted).
pub const KEYS: &[Key] = &[
    Key::choice("model", &["bm21"], "the model"),
    crate::keys::DESCRIPTION,
    crate::keys::DT_NS,
    Key::nums(
        "vehicle.suspension_stiffness_n_m",
        "N/m",
        2,
        1.0,
        1e10,
        "k1, k2 (Table 1)",
    ),
    // Dampers of 10⁶ N·s/m and more make the axles' modes too fast for the
    // tick's integration (a fault at 10⁹: the profile fuzzer).
    Key::nums(
        "vehicle.suspension_damping_n_s_m",
        "N·s/m",
        2,
        0.0,
        1e6,
        "c1, c2",
    ),
    Key::nums(
        "vehicle.tyre_stiffness_n_m",
        "N/m",
        4,
        1.0,
        1e10,
        "k01..k04 (rear per tyre)",
    ),
    Key::nums(
        "vehicle.tyre_damping_n_s_m",
        "N·s/m",
        4,
        0.0,
        1e6,
        "c01..c04",
    ),
    Key::num("vehicle.front_axle_mass_kg", "kg", 10.0, 1e5, "m1"),
    Key::num("vehicle.body_mass_kg", "kg", 100.0, 1e6, "m_b"),
    Key::num(
        "vehicle.front_axle_roll_inertia_kg_m2",
        "kg·m²",
        1.0,
        1e6,
        "J_x1",
    ),
    Key::num("vehicle.body_roll_inertia_kg_m2", "kg·m²", 10.0, 1e7, "J_x"),
    Key::num(
        "vehicle.body_pitch_inertia_kg_m2",
        "kg·m²",
        10.0,
        1e7,
        "J_y",
    ),
    Key::num(
        "vehicle.a_m",
        "m",
        0.05,
        20.0,
        "a, front axle to the body's CG",
    ),
    Key::num(
        "vehicle.b_m",
        "m",
        0.05,
        20.0,
        "b, rear axle to the body's CG",
    ),
    Key::num("vehicle.spring_half_track_m", "m", 0.1, 5.0, "A"),
    Key::num("vehicle.tyre_half_track_m", "m", 0.1, 5.0, "B"),
    // assumed: truck tyres relax over 0.3-1.5 m; a decade around.
    Key::num("tyres.relaxation_length_long_m", "m", 0.05, 5.0, "σ_κ"),
    Key::num("tyres.relaxation_length_lat_m", "m", 0.05, 5.0, "σ_α"),
    // assumed: a rubber carcass always damps; at 0 the tyres' relaxation
    // mode never decays (the profile fuzzer).
    Key::num(
        "tyres.carcass_damping_ratio",
        "",
        0.01,
        2.0,
        "the carcass's damping ratio",
    ),
    Key::num(
        "launcher.elevation_deg",
        "°",
        ELEVATION_DEG.0,
        ELEVATION_DEG.1,
        "φ",
    ),
    Key::num(
        "launcher.traverse_deg",
        "°",
        TRAVERSE_DEG.0,
        TRAVERSE_DEG.1,
        "β, positive right",
    ),
    Key::nums(
        "launcher.tube1_point_m",
        "m",
        3,
        -10.0,
        10.0,
        "tube 1's force point from the body's CG",
    ),
    Key::num(
        "launcher.tube_pitch_m",
        "m",
        0.01,
        1.0,
        "tube spacing in the 4 × 10 pack",
    ),
    Key::num(
        "rocket.mass_kg",
        "kg",
        1.0,
        1000.0,
        "at launch (and at most 5 % of the body)",
    ),
    Key::num(
        "rocket.tube_travel_m",
        "m",
        0.5,
        6.0,
        "from the force point to the muzzle",
    )
    .optional(),
    Key::num("firing.detent_force_n", "N", -1e6, 1e6, "F_k"),
    Key::num("firing.braking_time_s", "s", 1e-4, 1.0, "t_k"),
    Key::num("firing.guide_force_start_n", "N", -1e6, 1e6, "F_c1"),
    Key::num("firing.guide_force_end_n", "N", -1e6, 1e6, "F_c2"),
    Key::num("firing.muzzle_exit_s", "s", 1e-3, 1.0, "t_c (after t_k)"),
    Key::num("firing.exhaust_peak_n", "N", -1e6, 1e6, "F_e"),
    Key::num("firing.exhaust_duration_s", "s", 1e-3, 1.0, "T_e"),
    Key {
        kind: Kind::Integers {
            len: (1, TUBES),
            min: 1,
            max: TUBES as i64,
        },
        ..Key::int(
            "salvo.tubes",
            "",
            1,
            TUBES as i64,
            "tubes in firing order, each once",
        )
    },
    Key::pos("salvo.delay_s", "s", 10.0, "Ts, between shots"),
];

impl Bm21Profile {
    /// The model's RK4 sub-step (0.5 ms at a 1 ms tick).
    pub fn rk4_step(&self) -> crate::integrable::Rk4Step {
        let substeps = (self.sim.dt_ns as f64 / 5e5).round().max(1.0);
        crate::integrable::Rk4Step {
            h_s: self.sim.dt_ns as f64 * 1e-9 / substeps,
            key: "sim.dt_ns",
            shown: format!("{} ns", self.sim.dt_ns),
            makers: "vehicle.suspension_stiffness_n_m, vehicle.suspension_damping_n_s_m, vehicle.tyre_stiffness_n_m, vehicle.tyre_damping_n_s_m, tyres.relaxation_length_long_m, tyres.relaxation_length_lat_m, tyres.carcass_damping_ratio, vehicle.front_axle_mass_kg, vehicle.front_axle_roll_inertia_kg_m2",
        }
    }

    /// What the keys decide together (each key alone: [`KEYS`]); every
    /// error names the file and the key.
    pub fn validate(&self, file: &str) -> Result<(), ProfileError> {
        let c = Check { file };
        let v = &self.vehicle;
        // Programs may lay the launcher their own way, within its limits.
        for (i, s) in self.programs.iter().enumerate() {
            if let Some(e) = s.elevation_deg {
                c.range(
                    &format!("program[{i}].elevation_deg"),
                    e,
                    ELEVATION_DEG.0,
                    ELEVATION_DEG.1,
                )?;
            }
            if let Some(t) = s.traverse_deg {
                c.range(
                    &format!("program[{i}].traverse_deg"),
                    t,
                    TRAVERSE_DEG.0,
                    TRAVERSE_DEG.1,
                )?;
            }
        }
        c.range(
            "rocket.mass_kg",
            self.rocket.mass_kg,
            1.0,
            0.05 * v.body_mass_kg,
        )?;
        let f = &self.firing;
        c.range(
            "firing.muzzle_exit_s",
            f.muzzle_exit_s,
            f.braking_time_s + 1e-3,
            1.0,
        )?;
        let s = &self.salvo;
        for (i, t) in s.tubes.iter().enumerate() {
            if s.tubes[..i].contains(t) {
                return Err(ProfileError::Invalid {
                    file: file.into(),
                    key: format!("salvo.tubes[{i}]"),
                    value: t.to_string(),
                    why: "this tube is already in the salvo (each tube holds one rocket)".into(),
                });
            }
        }
        // The vehicle must still have a mass and inertias after the salvo.
        if let Err((n, which)) = super::model::check_masses(&self.params(self.sim.dt_ns)) {
            return Err(ProfileError::Invalid {
                file: file.into(),
                key: "rocket.mass_kg".into(),
                value: self.rocket.mass_kg.to_string(),
                why: format!(
                    "after {n} rounds the vehicle's {which} mass matrix is not positive definite: the rockets gone weigh more, or sat farther out, than vehicle.body_mass_kg and its inertias hold"
                ),
            });
        }
        Ok(())
    }

    /// The salvo as a program named `salvo` (one shot per tube, Ts apart),
    /// ahead of the profile's own programs.
    pub fn program_specs(&self) -> Vec<crate::program::ProgramSpec> {
        let mut v = vec![crate::program::ProgramSpec {
            name: "salvo".into(),
            description: "the profile's [salvo]".into(),
            shots: Some(self.salvo.tubes.len() as u32),
            interval: Some(format!("{}ms", (self.salvo.delay_s * 1e3).round() as u64)),
            at: None,
            elevation_deg: None,
            traverse_deg: None,
        }];
        v.extend(self.programs.iter().cloned());
        v
    }

    /// The launcher's own laying (elevation, traverse), degrees.
    pub fn laying_deg(&self) -> (f64, f64) {
        (self.launcher.elevation_deg, self.launcher.traverse_deg)
    }

    /// The model's parameters at tick `dt_ns`.
    pub fn params(&self, dt_ns: u64) -> Bm21Params {
        let v = &self.vehicle;
        let vertical = VerticalParams {
            k_susp: v.suspension_stiffness_n_m,
            c_susp: v.suspension_damping_n_s_m,
            k_tyre: v.tyre_stiffness_n_m,
            c_tyre: v.tyre_damping_n_s_m,
            m_axle: v.front_axle_mass_kg,
            m_body: v.body_mass_kg,
            j_axle_x: v.front_axle_roll_inertia_kg_m2,
            j_body_x: v.body_roll_inertia_kg_m2,
            j_body_y: v.body_pitch_inertia_kg_m2,
            a: v.a_m,
            b: v.b_m,
            spring_half_track: v.spring_half_track_m,
            tyre_half_track: v.tyre_half_track_m,
        };
        let horizontal = HorizontalParams::from_table_1(
            &vertical,
            STANDARD_GRAVITY_M_PER_S2,
            TyreParams {
                sigma_long_m: self.tyres.relaxation_length_long_m,
                sigma_lat_m: self.tyres.relaxation_length_lat_m,
                damping_ratio: self.tyres.carcass_damping_ratio,
            },
        );
        let l = &self.launcher;
        let f = &self.firing;
        let mut order = [0usize; TUBES];
        for (i, t) in self.salvo.tubes.iter().enumerate() {
            order[i] = *t as usize - 1;
        }
        Bm21Params {
            vertical,
            horizontal,
            force: FiringForce {
                f_k_n: f.detent_force_n,
                t_k_s: f.braking_time_s,
                f_c1_n: f.guide_force_start_n,
                f_c2_n: f.guide_force_end_n,
                t_c_s: f.muzzle_exit_s,
                f_e_n: f.exhaust_peak_n,
                t_e_s: f.exhaust_duration_s,
            },
            elevation_rad: l.elevation_deg.to_radians(),
            traverse_rad: l.traverse_deg.to_radians(),
            rocket_mass_kg: self.rocket.mass_kg,
            tube_points: super::model::pack_points(l.tube1_point_m, l.tube_pitch_m),
            dt_ns,
            substeps: ((dt_ns as f64 / 5e5).round() as u32).max(1),
            order,
            rounds: self.salvo.tubes.len(),
            tube_length_m: self.rocket.tube_travel_m,
            layings: crate::program::layings(self.laying_deg(), &self.program_specs())
                .into_iter()
                .map(|(e, t)| (e.to_radians(), t.to_radians()))
                .collect(),
        }
    }

    /// The 9M22U's flight parameters with this profile's rocket mass and
    /// tube travel.
    pub fn rocket_params(&self) -> super::flight::RocketParams {
        super::flight::RocketParams {
            mass_kg: self.rocket.mass_kg,
            tube_travel_m: self.rocket.tube_travel_m,
            exit_time_s: self.firing.muzzle_exit_s,
            release_time_s: self.firing.braking_time_s,
            ..super::flight::RocketParams::m9m22u()
        }
    }
}
