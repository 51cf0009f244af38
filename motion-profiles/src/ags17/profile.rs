//! The `ags17` profile: its TOML tables, the checks that name the file and
//! the key, and the gun they build. The values and their sources are in
//! `profiles/ags17.toml`.

use serde::Deserialize;

use super::ballistics::{InteriorParams, PressureForm};
use super::buffer::{BufferParams, Oil};
use super::check::Refused;
use super::cycle::{BoltParams, CycleParams};
use super::gun::{Gun, GunGeometry};
use super::mount::{Contact, Joint, Mount, MountParams};
use crate::check::{ProfileError, SimSettings};
use crate::keys::{Key, Kind};

/// Most rounds the box may hold (the executive's fire table and the
/// programs' limit: [`crate::program::MAX_PROGRAM_SHOTS`]).
pub const MAX_BOX_ROUNDS: u32 = 40;

/// Exits one step can hold: a cycle lasts at least the firing delay, and a
/// tick that could hold more rounds is refused at load (and at build, for
/// another tick).
pub const MAX_EXITS: usize = 32;

/// Most sub-steps of one phase in a tick (the tick's cost bound: ~1000
/// RK4 steps are a few hundred µs).
pub const MAX_SUBSTEPS_PER_TICK: f64 = 1000.0;

/// `[integration]`: the sub-steps inside a tick, by phase.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Integration {
    /// While the gas acts (the shot and its after-effect), µs.
    pub shot_step_us: f64,
    /// While the bolt moves with the gas gone, µs.
    pub cycle_step_us: f64,
    /// With the bolt closed (the gun on its tripod), µs.
    pub rest_step_us: f64,
}

/// `[round]`: the round, the propellant and the bore.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RoundToml {
    /// ω, kg.
    pub charge_kg: f64,
    /// f, J/kg.
    pub force_j_per_kg: f64,
    /// α, m³/kg.
    pub covolume_m3_per_kg: f64,
    /// δ, kg/m³.
    pub density_kg_per_m3: f64,
    /// χ.
    pub chi: f64,
    /// λ of the form function.
    pub lambda: f64,
    /// I_k, Pa·s.
    pub impulse_pa_s: f64,
    /// k.
    pub adiabatic_exponent: f64,
    /// m, kg.
    pub grenade_kg: f64,
    /// φ.
    pub secondary_work_coefficient: f64,
    /// Bore diameter, m.
    pub caliber_m: f64,
    /// Diameter of the case base the gas pushes the bolt with, m.
    pub case_base_diameter_m: f64,
    /// l_d, m.
    pub travel_m: f64,
    /// w0, m³.
    pub chamber_m3: f64,
    /// p0, Pa.
    pub shot_start_pa: f64,
    /// The primer's pressure at ignition, Pa.
    pub ignition_pa: f64,
    /// Pa.
    pub ambient_pa: f64,
    /// 1/s.
    pub heat_loss_per_s: f64,
    /// `"energy-balance"` or `"printed"` (eq. 7 as printed).
    pub pressure_form: String,
    /// J_g, kg·m².
    pub grenade_spin_inertia_kg_m2: f64,
    /// Rifling: travel per turn, m.
    pub twist_m: f64,
}

/// `[buffer]`: the hydraulic buffer (eqs. 1-3, Table 2).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BufferToml {
    /// `"steol-m"`, `"ay"` or `"petroleum"`.
    pub oil: String,
    /// A_t, m².
    pub piston_area_m2: f64,
    /// a_0, m².
    pub groove_area_m2: f64,
    /// a_1, m².
    pub hole_area_m2: f64,
    /// m.
    pub section1_m: f64,
    /// λ, m.
    pub section2_m: f64,
    /// k (recoil).
    pub drag_recoil: f64,
    /// k (return).
    pub drag_return: f64,
    /// Scale of every flow area (the study's ±5 %).
    pub flow_area_scale: f64,
}

/// `[bolt]`: the free bolt, its spring, stops and feed.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoltToml {
    /// m2, kg.
    pub mass_kg: f64,
    /// m.
    pub stroke_m: f64,
    /// N.
    pub spring_preload_n: f64,
    /// N/m.
    pub spring_rate_n_per_m: f64,
    /// Restitution at the rear stop.
    pub rear_restitution: f64,
    /// Restitution at closing.
    pub front_restitution: f64,
    /// N.
    pub friction_n: f64,
    /// Start of the feed segment, m of travel.
    pub feed_start_m: f64,
    /// End of the feed segment, m.
    pub feed_end_m: f64,
    /// The feed's resistance, N.
    pub feed_n: f64,
    /// Closed to the next ignition while the trigger is held, s.
    pub firing_delay_s: f64,
    /// Travel at which the case leaves the chamber, m.
    pub breech_open_m: f64,
    /// The after-effect ends at this pressure, Pa.
    pub after_effect_end_pa: f64,
    /// Below this closing speed the bolt stays closed, m/s.
    pub closed_speed_m_s: f64,
}

/// `[gun]`: the body with the tripod, the barrel and the box.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GunToml {
    /// m1 without the box's rounds, kg.
    pub mass_kg: f64,
    /// Principal moments at the centre of mass, kg·m².
    pub inertia_kg_m2: [f64; 3],
    /// Barrel elevation, degrees.
    pub elevation_deg: f64,
    /// The closed bolt's centre of mass from the body's, m.
    pub bolt_at_m: [f64; 3],
    /// The seated grenade's, m.
    pub grenade_at_m: [f64; 3],
    /// The box's rounds', m.
    pub box_at_m: [f64; 3],
    /// Rounds in a full box, the chambered one included.
    pub box_rounds: u32,
    /// m/s².
    pub gravity_m_per_s2: f64,
}

/// `[tripod]`: the feet on the ground.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TripodToml {
    /// `"unilateral"` (a foot may lift) or `"bilateral"` (linear springs).
    pub contact: String,
    /// The feet from the centre of mass, m.
    pub feet_at_m: [[f64; 3]; 3],
}

/// `[ground]`: the soil under each foot.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GroundToml {
    /// Along x and y, N/m.
    pub horizontal_stiffness_n_per_m: f64,
    /// Along z, N/m.
    pub vertical_stiffness_n_per_m: f64,
    /// N·s/m.
    pub horizontal_damping_n_s_per_m: f64,
    /// N·s/m.
    pub vertical_damping_n_s_per_m: f64,
    /// Coulomb friction of a unilateral foot on the soil.
    pub friction_coefficient: f64,
}

/// `[gunner]`: the gunner's elastic-damping connection.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GunnerToml {
    /// Where the gunner holds the gun (the shoulder), from the centre of mass, m.
    pub at_m: [f64; 3],
    /// N/m along x, y, z.
    pub stiffness_n_per_m: [f64; 3],
    /// N·s/m along x, y, z.
    pub damping_n_s_per_m: [f64; 3],
}

/// `[study]`: what one case of `launchsim sweep` fires.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudyToml {
    /// A burst of this many rounds from rest (sweepable: the burst length).
    pub burst_rounds: u32,
}

/// A whole `ags17` profile.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ags17Profile {
    /// Always `"ags17"`.
    pub model: String,
    /// One line on what it is.
    pub description: String,
    /// Executive settings.
    pub sim: SimSettings,
    /// Sub-steps.
    pub integration: Integration,
    /// The round.
    pub round: RoundToml,
    /// The buffer.
    pub buffer: BufferToml,
    /// The bolt.
    pub bolt: BoltToml,
    /// The gun body.
    pub gun: GunToml,
    /// The tripod.
    pub tripod: TripodToml,
    /// The ground.
    pub ground: GroundToml,
    /// The gunner.
    pub gunner: GunnerToml,
    /// The sweep's case.
    pub study: StudyToml,
    /// Bursts (`[[program]]`).
    #[serde(default, rename = "program")]
    pub programs: Vec<crate::program::ProgramSpec>,
}

/// Every key of an AGS-17 profile, its unit and its admissible range
/// ([`crate::keys`]): a 30 mm automatic grenade launcher's class, wide
/// (seed 003 prints few inputs; `profiles/ags17.toml` cites or assumes
/// each bundled value). What the keys decide together, and the parts' own
/// relations (a charge that fits its chamber, a spring that closes the
/// bolt), are [`Ags17Profile::validate`]'s.
pub const KEYS: &[Key] = &[
    Key::choice("model", &["ags17"], "the model"),
    crate::keys::DESCRIPTION,
    crate::keys::DT_NS,
    Key::num(
        "integration.shot_step_us",
        "µs",
        0.1,
        50_000.0,
        "sub-step while the gas acts (at most the tick)",
    ),
    Key::num(
        "integration.cycle_step_us",
        "µs",
        0.1,
        50_000.0,
        "while the bolt moves",
    ),
    Key::num(
        "integration.rest_step_us",
        "µs",
        0.1,
        50_000.0,
        "with the bolt closed",
    ),
    Key::num("round.charge_kg", "kg", 1e-5, 0.1, "ω, the charge"),
    Key::num(
        "round.force_j_per_kg",
        "J/kg",
        1e5,
        2e6,
        "f, the propellant's force",
    ),
    Key::num("round.covolume_m3_per_kg", "m³/kg", 0.0, 0.01, "α"),
    Key::num(
        "round.density_kg_per_m3",
        "kg/m³",
        500.0,
        3000.0,
        "δ, the powder's",
    ),
    Key::num("round.chi", "", 0.1, 10.0, "χ of the form function"),
    Key::num("round.lambda", "", -1.0, 1.0, "λ of the form function"),
    Key::num(
        "round.impulse_pa_s",
        "Pa·s",
        100.0,
        1e7,
        "I_k, the burning's",
    ),
    Key::num(
        "round.adiabatic_exponent",
        "",
        1.0,
        1.67,
        "k of the gas (above 1)",
    )
    .with_kind(Kind::Number {
        min: 1.0,
        max: 1.67,
        above_min: true,
    }),
    Key::num("round.grenade_kg", "kg", 0.01, 10.0, "m, the grenade"),
    Key::num("round.secondary_work_coefficient", "", 1.0, 3.0, "φ"),
    Key::num("round.caliber_m", "m", 0.005, 0.2, "the bore's diameter"),
    Key::num(
        "round.case_base_diameter_m",
        "m",
        0.005,
        0.3,
        "the case base the gas pushes the bolt with",
    ),
    Key::num(
        "round.travel_m",
        "m",
        0.01,
        5.0,
        "l_d, the grenade's travel in the bore",
    ),
    Key::num("round.chamber_m3", "m³", 1e-7, 1e-2, "w0"),
    Key::num(
        "round.shot_start_pa",
        "Pa",
        1e5,
        1e9,
        "p0, the shot-start pressure",
    ),
    Key::num(
        "round.ignition_pa",
        "Pa",
        1e3,
        1e9,
        "the primer's pressure at ignition",
    ),
    Key::num("round.ambient_pa", "Pa", 0.0, 1e6, "the air's"),
    Key::num(
        "round.heat_loss_per_s",
        "1/s",
        0.0,
        1e4,
        "the gas's heat loss rate",
    ),
    Key::choice(
        "round.pressure_form",
        &["energy-balance", "printed"],
        "eq. 7: the energy balance, or as printed",
    ),
    Key::pos(
        "round.grenade_spin_inertia_kg_m2",
        "kg·m²",
        1.0,
        "J_g, about the bore's axis",
    ),
    Key::num(
        "round.twist_m",
        "m",
        0.05,
        100.0,
        "the rifling's travel per turn",
    ),
    Key::choice(
        "buffer.oil",
        &["steol-m", "ay", "petroleum"],
        "Table 2's oil",
    ),
    // assumed: a 36 mm piston at most in a 30 mm gun's buffer; the force
    // grows with A_t³ and past ~3e-3 m² the bolt's equation is too stiff
    // for its sub-step (the profile fuzzer: a fault at 4e-3; 2e-3 already
    // locks the bolt, a short recoil).
    Key::num("buffer.piston_area_m2", "m²", 1e-7, 1e-3, "A_t"),
    Key::num(
        "buffer.groove_area_m2",
        "m²",
        0.0,
        1e-2,
        "a_0, the groove's flow area",
    ),
    Key::num(
        "buffer.hole_area_m2",
        "m²",
        1e-8,
        1e-2,
        "a_1, the piston's hole",
    ),
    Key::num(
        "buffer.section1_m",
        "m",
        0.0,
        0.5,
        "the groove's full-area length",
    ),
    Key::num(
        "buffer.section2_m",
        "m",
        1e-4,
        0.5,
        "λ, where it closes to the hole",
    ),
    Key::num("buffer.drag_recoil", "", 0.1, 10.0, "k, recoil"),
    Key::num("buffer.drag_return", "", 0.1, 10.0, "k, return"),
    Key::num(
        "buffer.flow_area_scale",
        "",
        0.5,
        2.0,
        "every flow area scaled (the study's ±5 %)",
    ),
    Key::num("bolt.mass_kg", "kg", 0.1, 50.0, "m2, the free bolt"),
    Key::num("bolt.stroke_m", "m", 0.01, 0.5, "to the rear stop"),
    Key::num(
        "bolt.spring_preload_n",
        "N",
        0.0,
        1e4,
        "the return spring's preload",
    ),
    Key::num("bolt.spring_rate_n_per_m", "N/m", 0.0, 1e6, "its rate"),
    Key::num("bolt.rear_restitution", "", 0.0, 1.0, "at the rear stop"),
    Key::num(
        "bolt.front_restitution",
        "",
        0.0,
        0.99,
        "at closing (below 1: it must close)",
    ),
    Key::num("bolt.friction_n", "N", 0.0, 1e4, "Coulomb friction"),
    Key::num(
        "bolt.feed_start_m",
        "m",
        0.0,
        0.5,
        "the feed segment's start",
    ),
    Key::num("bolt.feed_end_m", "m", 0.0, 0.5, "its end"),
    Key::num("bolt.feed_n", "N", 0.0, 1e4, "the feed's resistance"),
    Key::num(
        "bolt.firing_delay_s",
        "s",
        0.0,
        1.0,
        "closed to the next ignition",
    ),
    Key::num(
        "bolt.breech_open_m",
        "m",
        1e-4,
        0.5,
        "where the case leaves the chamber",
    ),
    Key::num(
        "bolt.after_effect_end_pa",
        "Pa",
        1e3,
        1e9,
        "the after-effect ends at this pressure",
    ),
    Key::num(
        "bolt.closed_speed_m_s",
        "m/s",
        1e-4,
        10.0,
        "below this closing speed the bolt stays closed",
    ),
    Key::num(
        "gun.mass_kg",
        "kg",
        1.0,
        1000.0,
        "m1, the body with the tripod",
    ),
    Key::nums(
        "gun.inertia_kg_m2",
        "kg·m²",
        3,
        1e-3,
        1e4,
        "principal moments at the centre of mass",
    ),
    Key::num(
        "gun.elevation_deg",
        "°",
        -10.0,
        70.0,
        "the barrel's (the AGS-17 lays from −10° to 70°)",
    ),
    Key::nums(
        "gun.bolt_at_m",
        "m",
        3,
        -2.0,
        2.0,
        "the closed bolt's centre of mass from the body's",
    ),
    Key::nums(
        "gun.grenade_at_m",
        "m",
        3,
        -2.0,
        2.0,
        "the seated grenade's",
    ),
    Key::nums("gun.box_at_m", "m", 3, -2.0, 2.0, "the box's rounds'"),
    Key::int(
        "gun.box_rounds",
        "",
        1,
        MAX_BOX_ROUNDS as i64,
        "rounds in a full box, the chambered one included",
    ),
    Key::num("gun.gravity_m_per_s2", "m/s²", 1.0, 30.0, "g"),
    Key::choice(
        "tripod.contact",
        &["unilateral", "bilateral"],
        "a foot may lift, or linear springs",
    ),
    Key::points(
        "tripod.feet_at_m",
        "m",
        3,
        3,
        -3.0,
        3.0,
        "the three feet from the centre of mass",
    ),
    Key::num(
        "ground.horizontal_stiffness_n_per_m",
        "N/m",
        100.0,
        1e10,
        "the soil under a foot, along x and y",
    ),
    Key::num(
        "ground.vertical_stiffness_n_per_m",
        "N/m",
        100.0,
        1e10,
        "along z",
    ),
    Key::num(
        "ground.horizontal_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "along x and y",
    ),
    Key::num(
        "ground.vertical_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "along z",
    ),
    // assumed: soil under a tripod's feet grips at 0.3-1; below 0.1 the
    // tripod slides after every shot and never settles (the profile fuzzer).
    Key::num(
        "ground.friction_coefficient",
        "",
        0.1,
        5.0,
        "a unilateral foot's Coulomb friction",
    ),
    Key::nums(
        "gunner.at_m",
        "m",
        3,
        -3.0,
        3.0,
        "where the gunner holds the gun",
    ),
    Key::nums(
        "gunner.stiffness_n_per_m",
        "N/m",
        3,
        0.0,
        1e7,
        "the gunner along x, y, z",
    ),
    Key::nums(
        "gunner.damping_n_s_per_m",
        "N·s/m",
        3,
        0.0,
        1e6,
        "along x, y, z",
    ),
    Key::int(
        "study.burst_rounds",
        "",
        1,
        MAX_BOX_ROUNDS as i64,
        "the sweep's burst from rest",
    ),
];

fn disc(d: f64) -> f64 {
    std::f64::consts::PI * 0.25 * d * d
}

impl Ags17Profile {
    /// The oil.
    pub fn oil(&self) -> Option<Oil> {
        [Oil::SteolM, Oil::Ay, Oil::Petroleum]
            .into_iter()
            .find(|o| o.name() == self.buffer.oil)
    }

    /// The feet's contact law.
    pub fn contact(&self) -> Option<Contact> {
        match self.tripod.contact.as_str() {
            "unilateral" => Some(Contact::Unilateral),
            "bilateral" => Some(Contact::Bilateral),
            _ => None,
        }
    }

    fn form(&self) -> Option<PressureForm> {
        match self.round.pressure_form.as_str() {
            "energy-balance" => Some(PressureForm::EnergyBalance),
            "printed" => Some(PressureForm::Printed),
            _ => None,
        }
    }

    /// The round's interior ballistics.
    pub fn interior(&self) -> InteriorParams {
        let r = &self.round;
        InteriorParams {
            charge_kg: r.charge_kg,
            force_j_per_kg: r.force_j_per_kg,
            covolume_m3_per_kg: r.covolume_m3_per_kg,
            density_kg_per_m3: r.density_kg_per_m3,
            chi: r.chi,
            lambda: r.lambda,
            impulse_pa_s: r.impulse_pa_s,
            gamma: r.adiabatic_exponent,
            projectile_kg: r.grenade_kg,
            phi: r.secondary_work_coefficient,
            bore_area_m2: disc(r.caliber_m),
            breech_area_m2: disc(r.case_base_diameter_m),
            travel_m: r.travel_m,
            chamber_m3: r.chamber_m3,
            shot_start_pa: r.shot_start_pa,
            ambient_pa: r.ambient_pa,
            heat_loss_per_s: r.heat_loss_per_s,
            form: self.form().unwrap_or(PressureForm::EnergyBalance),
        }
    }

    /// The automatic's parameters.
    pub fn cycle(&self) -> CycleParams {
        let (b, f) = (&self.bolt, &self.buffer);
        CycleParams {
            round: self.interior(),
            buffer: BufferParams {
                oil: self.oil().unwrap_or(Oil::SteolM),
                piston_area_m2: f.piston_area_m2,
                groove_area_m2: f.groove_area_m2,
                hole_area_m2: f.hole_area_m2,
                section1_m: f.section1_m,
                section2_m: f.section2_m,
                drag_recoil: f.drag_recoil,
                drag_return: f.drag_return,
                area_scale: f.flow_area_scale,
            },
            bolt: BoltParams {
                mass_kg: b.mass_kg,
                stroke_m: b.stroke_m,
                spring_preload_n: b.spring_preload_n,
                spring_rate_n_per_m: b.spring_rate_n_per_m,
                rear_restitution: b.rear_restitution,
                front_restitution: b.front_restitution,
                friction_n: b.friction_n,
                feed_m: (b.feed_start_m, b.feed_end_m),
                feed_n: b.feed_n,
                firing_delay_s: b.firing_delay_s,
                breech_open_m: b.breech_open_m,
                after_effect_end_pa: b.after_effect_end_pa,
                closed_speed_m_s: b.closed_speed_m_s,
            },
            ignition_pa: self.round.ignition_pa,
        }
    }

    /// The body on its tripod.
    pub fn mount(&self) -> MountParams {
        let g = &self.ground;
        let foot = |at_m: [f64; 3]| Joint {
            at_m,
            stiffness_n_per_m: [
                g.horizontal_stiffness_n_per_m,
                g.horizontal_stiffness_n_per_m,
                g.vertical_stiffness_n_per_m,
            ],
            damping_n_s_per_m: [
                g.horizontal_damping_n_s_per_m,
                g.horizontal_damping_n_s_per_m,
                g.vertical_damping_n_s_per_m,
            ],
        };
        let feet = self.tripod.feet_at_m;
        MountParams {
            mass_kg: self.gun.mass_kg,
            inertia_kg_m2: self.gun.inertia_kg_m2,
            feet: [foot(feet[0]), foot(feet[1]), foot(feet[2])],
            contact: self.contact().unwrap_or(Contact::Unilateral),
            gunner: Joint {
                at_m: self.gunner.at_m,
                stiffness_n_per_m: self.gunner.stiffness_n_per_m,
                damping_n_s_per_m: self.gunner.damping_n_s_per_m,
            },
            gravity_m_per_s2: self.gun.gravity_m_per_s2,
            friction_coefficient: self.ground.friction_coefficient,
        }
    }

    /// What the tripod carries besides the body at equilibrium, loaded:
    /// the closed bolt, the chambered grenade and the box's other rounds.
    pub fn carried(&self) -> [(f64, [f64; 3]); 3] {
        let mg = self.round.grenade_kg;
        [
            (self.bolt.mass_kg, self.gun.bolt_at_m),
            (mg, self.gun.grenade_at_m),
            (
                mg * f64::from(self.gun.box_rounds.saturating_sub(1)),
                self.gun.box_at_m,
            ),
        ]
    }

    /// Where the moving parts sit.
    pub fn geometry(&self) -> GunGeometry {
        let g = &self.gun;
        GunGeometry {
            elevation_rad: g.elevation_deg.to_radians(),
            bolt_at_m: g.bolt_at_m,
            grenade_at_m: g.grenade_at_m,
            grenade_spin_kg_m2: self.round.grenade_spin_inertia_kg_m2,
            twist_m: self.round.twist_m,
            box_at_m: g.box_at_m,
            box_rounds: g.box_rounds,
        }
    }

    /// The gun (`fixed_body`: clamped, the automatic alone).
    pub fn build_gun(&self, fixed_body: bool) -> Result<Gun, super::mount::MountError> {
        Ok(Gun::new(
            Mount::new(self.mount())?.carrying(&self.carried())?,
            self.cycle(),
            self.geometry(),
            fixed_body,
        ))
    }

    /// The model's longest RK4 sub-step (the gun at rest on its tripod).
    pub fn rk4_step(&self) -> crate::integrable::Rk4Step {
        let i = &self.integration;
        let (us, key) = [
            (i.rest_step_us, "integration.rest_step_us"),
            (i.cycle_step_us, "integration.cycle_step_us"),
            (i.shot_step_us, "integration.shot_step_us"),
        ]
        .into_iter()
        .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a });
        crate::integrable::Rk4Step {
            h_s: us * 1e-6,
            key,
            shown: format!("{us} µs"),
            makers: "ground.horizontal_stiffness_n_per_m, ground.vertical_stiffness_n_per_m, ground.horizontal_damping_n_s_per_m, ground.vertical_damping_n_s_per_m, gunner.stiffness_n_per_m, gunner.damping_n_s_per_m, gun.mass_kg, gun.inertia_kg_m2",
        }
    }

    /// What the loader can prove before a gun is built beyond each key's
    /// range ([`KEYS`]): the sub-steps against the tick, the parts' own
    /// refusals mapped to their keys, the statics of the tripod, the
    /// programs against the box.
    pub fn validate(&self, file: &str) -> Result<(), ProfileError> {
        let invalid = |key: &str, value: String, why: String| ProfileError::Invalid {
            file: file.to_string(),
            key: key.to_string(),
            value,
            why,
        };
        let dt_us = self.sim.dt_ns as f64 / 1e3;
        // The shortest cycle is the firing delay: a tick must not hold more
        // rounds than a step reports (the model refuses it at build too,
        // for a tick other than the profile's).
        let most = MAX_EXITS as f64;
        if self.sim.dt_ns as f64 * 1e-9 > self.bolt.firing_delay_s * most {
            return Err(invalid(
                "bolt.firing_delay_s",
                format!("{} s", self.bolt.firing_delay_s),
                format!(
                    "a tick (sim.dt_ns = {} ns) could hold more than {most} rounds: the delay must be at least a {most}th of the tick",
                    self.sim.dt_ns
                ),
            ));
        }
        for (key, v) in [
            ("integration.shot_step_us", self.integration.shot_step_us),
            ("integration.cycle_step_us", self.integration.cycle_step_us),
            ("integration.rest_step_us", self.integration.rest_step_us),
        ] {
            if v > dt_us {
                return Err(invalid(
                    key,
                    format!("{v} µs"),
                    format!("a sub-step lies in [0.1 µs, the tick ({dt_us} µs)]"),
                ));
            }
            // The tick's worth of sub-steps must be bounded (the tick's cost).
            let most = MAX_SUBSTEPS_PER_TICK;
            if dt_us / v > most {
                return Err(invalid(
                    key,
                    format!("{v} µs"),
                    format!("more than {most} sub-steps per tick of sim.dt_ns"),
                ));
            }
        }
        let part = |table: &str, keys: &[(&str, &str)], r: Refused| {
            let key = keys
                .iter()
                .find(|(field, _)| *field == r.field)
                .map_or(r.field, |(_, k)| k);
            invalid(&format!("{table}.{key}"), r.value.to_string(), r.why)
        };
        const ROUND_KEYS: &[(&str, &str)] = &[
            ("gamma", "adiabatic_exponent"),
            ("projectile_kg", "grenade_kg"),
            ("phi", "secondary_work_coefficient"),
            ("bore_area_m2", "caliber_m"),
            ("breech_area_m2", "case_base_diameter_m"),
        ];
        self.interior()
            .check()
            .map_err(|r| part("round", ROUND_KEYS, r))?;
        let cycle = self.cycle();
        cycle
            .buffer
            .check()
            .map_err(|r| part("buffer", &[("area_scale", "flow_area_scale")], r))?;
        cycle
            .bolt
            .check()
            .map_err(|r| part("bolt", &[("feed_m", "feed_end_m")], r))?;
        Mount::new(self.mount())
            .and_then(|m| m.carrying(&self.carried()))
            .map_err(|e| {
                invalid(
                    "tripod.feet_at_m",
                    format!("{:?}", self.tripod.feet_at_m),
                    e.to_string(),
                )
            })?;
        let r = &self.round;
        let bad = |key: &str, v: f64, why: &str| Err(invalid(key, v.to_string(), why.into()));
        if !(r.ignition_pa > r.ambient_pa && r.ignition_pa < r.shot_start_pa) {
            return bad(
                "round.ignition_pa",
                r.ignition_pa,
                "the primer's pressure lies between the ambient and the shot-start pressure (else the shot never starts, or starts at ignition)",
            );
        }
        if !(self.bolt.after_effect_end_pa > r.ambient_pa
            && self.bolt.after_effect_end_pa < r.shot_start_pa)
        {
            return bad(
                "bolt.after_effect_end_pa",
                self.bolt.after_effect_end_pa,
                "the after-effect ends between the ambient and the shot-start pressure (at or below the ambient it never ends)",
            );
        }
        if 1.0 + 2.0 * r.lambda < 0.0 {
            return bad(
                "round.lambda",
                r.lambda,
                "the burnt fraction χ z (1 + λ z) must not fall while burning: 1 + 2λ ≥ 0",
            );
        }
        if self.bolt.front_restitution >= 1.0 {
            return bad(
                "bolt.front_restitution",
                self.bolt.front_restitution,
                "below 1: an elastic closing would rebound for ever and never close",
            );
        }
        // The bolt and the grenade move along one barrel axis.
        let e = [
            self.gun.elevation_deg.to_radians().cos(),
            0.0,
            self.gun.elevation_deg.to_radians().sin(),
        ];
        let d: [f64; 3] = std::array::from_fn(|i| self.gun.bolt_at_m[i] - self.gun.grenade_at_m[i]);
        let off = [
            d[1] * e[2] - d[2] * e[1],
            d[2] * e[0] - d[0] * e[2],
            d[0] * e[1] - d[1] * e[0],
        ];
        let off = (off[0] * off[0] + off[1] * off[1] + off[2] * off[2]).sqrt();
        if off > 1e-3 {
            return Err(invalid(
                "gun.bolt_at_m",
                format!("{:?}", self.gun.bolt_at_m),
                format!(
                    "the bolt and the grenade (gun.grenade_at_m) lie on the barrel's axis at gun.elevation_deg = {}°: {:.1} mm off it",
                    self.gun.elevation_deg,
                    off * 1e3
                ),
            ));
        }
        if !(1..=self.gun.box_rounds).contains(&self.study.burst_rounds) {
            return Err(invalid(
                "study.burst_rounds",
                self.study.burst_rounds.to_string(),
                format!("a burst of 1 to the box's {} rounds", self.gun.box_rounds),
            ));
        }
        for (i, p) in self.programs.iter().enumerate() {
            let shots =
                p.at.as_ref()
                    .map_or(p.shots.unwrap_or(0) as usize, Vec::len);
            if shots > self.gun.box_rounds as usize {
                return Err(invalid(
                    &format!("program[{i}].shots"),
                    shots.to_string(),
                    format!(
                        "a burst longer than the box ({} rounds, gun.box_rounds)",
                        self.gun.box_rounds
                    ),
                ));
            }
            if let Some((key, value)) = p.laying_key() {
                return Err(invalid(
                    &format!("program[{i}].{key}"),
                    value.to_string(),
                    "the ags17 model fires at its own laying (gun.elevation_deg): programs cannot lay it"
                        .into(),
                ));
            }
        }
        Ok(())
    }
}
