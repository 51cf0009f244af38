//! The `ww4` profile: its TOML tables, the checks that name the file and
//! the key, and the system they build. The values and their sources are
//! in `profiles/ww4.toml`.

use serde::Deserialize;

use super::carrier::{CarrierInput, HalfCar, RoadTable, iso8608_gd0_m3};
use super::isolation::{Gains, IsolationMode, ServoParams};
use super::launcher::{LauncherParams, MountParams, MountStops, ThrustReaction};
use super::model::Ww4Model;
use super::rocket::RocketParams;
use super::stability;
use super::system::{MAX_TUBES, System, Ww4Params};
use crate::check::{ProfileError, SimSettings};
use crate::keys::{Key, Kind};

/// `[integration]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Integration {
    /// The sub-step, µs.
    pub step_us: f64,
}

/// `[platform]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlatformToml {
    /// `m_w`, kg.
    pub mass_kg: f64,
    /// `I_w`, kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// The guide's pivot from the platform's centre of mass (forward, up), m.
    pub pivot_m: [f64; 2],
}

/// Every key of a WW-4 profile, its unit and its admissible range
/// ([`crate::keys`]): a remote 70 mm rocket module on an armoured vehicle's
/// roof, wide (seed 004 prints no numbers: `profiles/ww4.toml` assumes
/// nearly all of them). What keys decide together, and the built system's
/// stability, are [`Ww4Profile::validate`]'s.
pub const KEYS: &[Key] = &[
    Key::choice("model", &["ww4"], "the model"),
    crate::keys::DESCRIPTION,
    crate::keys::DT_NS,
    Key::num(
        "integration.step_us",
        "µs",
        1.0,
        50_000.0,
        "RK4 sub-step (at most the tick)",
    ),
    Key::num(
        "platform.mass_kg",
        "kg",
        10.0,
        1e5,
        "m_w, the module's platform",
    ),
    Key::num("platform.pitch_inertia_kg_m2", "kg·m²", 0.1, 1e5, "I_w"),
    Key::nums(
        "platform.pivot_m",
        "m",
        2,
        -3.0,
        3.0,
        "the guide's trunnion from the platform's centre of mass (forward, up)",
    ),
    Key::nums(
        "mounts.x_m",
        "m",
        2,
        -5.0,
        5.0,
        "the mounts ahead of the platform's centre of mass",
    ),
    Key::nums(
        "mounts.stiffness_n_per_m",
        "N/m",
        2,
        1e3,
        1e9,
        "k_w11, k_w12",
    ),
    Key::nums(
        "mounts.damping_n_s_per_m",
        "N·s/m",
        2,
        0.0,
        1e7,
        "c_w11, c_w12",
    ),
    Key::num(
        "mounts.travel_m",
        "m",
        1e-4,
        0.5,
        "the elements' travel either way (then the stops)",
    ),
    Key::num(
        "mounts.stop_stiffness_n_per_m",
        "N/m",
        1e3,
        1e11,
        "the end stops' (default ten times the element's)",
    )
    .optional(),
    Key::num(
        "mounts.stop_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "their damping (default ten times the element's)",
    )
    .optional(),
    Key::nums(
        "mounts.on_carrier_m",
        "m",
        2,
        -10.0,
        10.0,
        "the mounts ahead of the carrier's centre of mass",
    ),
    Key::num("guide.mass_kg", "kg", 1.0, 1e4, "m_v, the empty tubes"),
    Key::num("guide.pitch_inertia_kg_m2", "kg·m²", 0.01, 1e5, "I_v"),
    Key::nums(
        "guide.cg_m",
        "m",
        2,
        -5.0,
        5.0,
        "its centre of mass from the pivot (along, across)",
    ),
    Key::num(
        "guide.joint_stiffness_n_m_per_rad",
        "N·m/rad",
        10.0,
        1e9,
        "k_31, the elevation drive",
    ),
    Key::num(
        "guide.joint_damping_n_m_s_per_rad",
        "N·m·s/rad",
        0.0,
        1e7,
        "c_31",
    ),
    Key::num(
        "guide.elevation_deg",
        "°",
        -10.0,
        60.0,
        "the laid elevation",
    ),
    Key::num(
        "guide.pivot_height_m",
        "m",
        0.0,
        20.0,
        "the trunnions above the ground",
    ),
    Key::num("rocket.mass_kg", "kg", 0.5, 1000.0, "at launch"),
    Key::pos(
        "rocket.propellant_kg",
        "kg",
        500.0,
        "its propellant (less than its mass)",
    ),
    Key::num("rocket.burn_time_s", "s", 0.01, 60.0, "the motor's burn"),
    Key::num(
        "rocket.thrust_rise_s",
        "s",
        1e-4,
        1.0,
        "the ignition transient (shorter than the burn)",
    ),
    Key::num(
        "rocket.exhaust_velocity_m_s",
        "m/s",
        100.0,
        5000.0,
        "effective, thrust over mass flow",
    ),
    Key::num("rocket.diameter_m", "m", 0.01, 1.0, "calibre"),
    Key::num("rocket.length_m", "m", 0.1, 10.0, "length"),
    Key::num(
        "rocket.spin_at_burnout_rev_s",
        "rev/s",
        0.0,
        200.0,
        "from the canted nozzles",
    ),
    Key::num(
        "rocket.detent_n",
        "N",
        0.0,
        1e6,
        "the detent's release force",
    ),
    Key::num("rocket.travel_m", "m", 0.05, 10.0, "on the guide to exit"),
    Key::num(
        "rocket.rest_along_m",
        "m",
        -5.0,
        5.0,
        "the loaded rockets' centre of mass from the trunnions",
    ),
    Key::choice(
        "rocket.thrust_reaction",
        &["guide", "rocket"],
        "who takes the thrust's reaction",
    ),
    Key::nums(
        "pack.tubes_across_m",
        "m",
        1,
        -1.0,
        1.0,
        "the tubes' offsets across the guide, in firing order",
    )
    .with_kind(Kind::Numbers {
        len: (1, MAX_TUBES),
        min: -1.0,
        max: 1.0,
        above_min: false,
    }),
    Key::num(
        "pack.salvo_interval_s",
        "s",
        0.0,
        60.0,
        "the fire control's least interval",
    ),
    Key::choice(
        "isolation.mode",
        &["passive", "active", "off-faulted"],
        "the mounts' mode at the start",
    ),
    Key::num(
        "isolation.carrier_gain",
        "",
        -50.0,
        50.0,
        "k_s1, on the carrier's displacement",
    ),
    Key::num(
        "isolation.platform_gain",
        "",
        -50.0,
        50.0,
        "k_s2, on the platform's (checked: the loop must settle)",
    ),
    Key::num(
        "isolation.servo_time_constant_s",
        "s",
        0.0,
        1.0,
        "the servo's lag (0: ideal)",
    ),
    Key::pos(
        "isolation.servo_stroke_m",
        "m",
        0.5,
        "its stroke either way (inside the mounts' travel)",
    ),
    Key::num(
        "isolation.servo_rate_m_s",
        "m/s",
        1e-3,
        100.0,
        "its rate limit",
    ),
    Key::choice(
        "carrier.input",
        &["standing", "harmonic", "road"],
        "the carrier's motion",
    ),
    Key::num("carrier.fade_in_s", "s", 0.0, 60.0, "its fade-in from rest"),
    Key::num(
        "carrier.heave_m",
        "m",
        0.0,
        0.2,
        "harmonic: heave amplitude",
    ),
    Key::num(
        "carrier.pitch_rad",
        "rad",
        0.0,
        0.2,
        "harmonic: pitch amplitude",
    ),
    Key::num(
        "carrier.frequency_hz",
        "Hz",
        0.0,
        100.0,
        "harmonic: frequency",
    ),
    Key::num(
        "carrier.pitch_phase_deg",
        "°",
        -360.0,
        360.0,
        "harmonic: the pitch's phase after the heave",
    ),
    Key::choice(
        "carrier.road_class",
        &["A", "B", "C", "D", "E", "F", "G", "H"],
        "road: the ISO 8608 class",
    ),
    Key::num(
        "carrier.speed_m_s",
        "m/s",
        0.5,
        40.0,
        "road: the vehicle's speed",
    ),
    Key::int(
        "carrier.road_seed",
        "",
        0,
        i64::MAX,
        "road: which road of the class",
    ),
    Key::num(
        "carrier.road_length_m",
        "m",
        50.0,
        5000.0,
        "road: its repeat length",
    ),
    Key::num(
        "carrier.vehicle_mass_kg",
        "kg",
        100.0,
        1e6,
        "road: the vehicle's sprung mass",
    ),
    Key::num(
        "carrier.vehicle_pitch_inertia_kg_m2",
        "kg·m²",
        10.0,
        1e8,
        "road: its pitch inertia",
    ),
    Key::nums(
        "carrier.axle_m",
        "m",
        2,
        -10.0,
        10.0,
        "road: the axles ahead of its centre of mass (front, rear)",
    ),
    Key::nums(
        "carrier.suspension_stiffness_n_per_m",
        "N/m",
        2,
        1e3,
        1e9,
        "road: front, rear",
    ),
    Key::nums(
        "carrier.suspension_damping_n_s_per_m",
        "N·s/m",
        2,
        1.0,
        1e8,
        "road: front, rear",
    ),
    Key::choice(
        "study.exit",
        &["model", "prescribed"],
        "the sweep's exit: the model's, or prescribed",
    ),
    Key::num(
        "study.exit_elevation_deg",
        "°",
        -10.0,
        80.0,
        "prescribed: the exit elevation",
    ),
    Key::num(
        "study.exit_pitch_rate_rad_s",
        "rad/s",
        -5.0,
        5.0,
        "prescribed: the exit pitch rate",
    ),
];

/// `[mounts]`: front and rear.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MountsToml {
    /// Places ahead of the platform's centre of mass, m.
    pub x_m: [f64; 2],
    /// `k_w11`, `k_w12`, N/m.
    pub stiffness_n_per_m: [f64; 2],
    /// `c_w11`, `c_w12`, N·s/m.
    pub damping_n_s_per_m: [f64; 2],
    /// The elements' travel either way from static, m: there they meet
    /// their end stops.
    pub travel_m: f64,
    /// The end stops' stiffness, N/m (default: ten times the stiffer
    /// element's, [`STOP_STIFFNESS_FACTOR`]).
    #[serde(default)]
    pub stop_stiffness_n_per_m: Option<f64>,
    /// The end stops' damping, N·s/m (default: ten times the more damped
    /// element's).
    #[serde(default)]
    pub stop_damping_n_s_per_m: Option<f64>,
    /// Their places ahead of the carrier's centre of mass, m.
    pub on_carrier_m: [f64; 2],
}

/// A stop's stiffness and damping over the element's when the profile
/// names none (assumed: a rubber bump stop an order of magnitude stiffer
/// than the element; with the element's 10 % damping ratio this damps a
/// bounce on the stop at about 30 % of critical, as rubber does).
pub const STOP_STIFFNESS_FACTOR: f64 = 10.0;

impl MountsToml {
    /// The end stops.
    pub fn stops(&self) -> MountStops {
        let max = |v: [f64; 2]| v[0].max(v[1]);
        MountStops {
            travel_m: self.travel_m,
            stiffness_n_per_m: self
                .stop_stiffness_n_per_m
                .unwrap_or(STOP_STIFFNESS_FACTOR * max(self.stiffness_n_per_m)),
            damping_n_s_per_m: self
                .stop_damping_n_s_per_m
                .unwrap_or(STOP_STIFFNESS_FACTOR * max(self.damping_n_s_per_m)),
        }
    }
}

/// `[guide]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GuideToml {
    /// `m_v` (the empty tubes), kg.
    pub mass_kg: f64,
    /// `I_v` about its centre of mass, kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// Its centre of mass from the pivot (along, across), m.
    pub cg_m: [f64; 2],
    /// `k_w31`, N·m/rad.
    pub joint_stiffness_n_m_per_rad: f64,
    /// `c_w31`, N·m·s/rad.
    pub joint_damping_n_m_s_per_rad: f64,
    /// Laid elevation, degrees.
    pub elevation_deg: f64,
    /// The pivot's height above the ground, m.
    pub pivot_height_m: f64,
}

/// `[rocket]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RocketToml {
    /// kg.
    pub mass_kg: f64,
    /// kg.
    pub propellant_kg: f64,
    /// s.
    pub burn_time_s: f64,
    /// s.
    pub thrust_rise_s: f64,
    /// m/s.
    pub exhaust_velocity_m_s: f64,
    /// m.
    pub diameter_m: f64,
    /// m.
    pub length_m: f64,
    /// rev/s.
    pub spin_at_burnout_rev_s: f64,
    /// N.
    pub detent_n: f64,
    /// m.
    pub travel_m: f64,
    /// The centre of mass at rest, from the pivot along the guide, m.
    pub rest_along_m: f64,
    /// `"rocket"` or `"guide"` (the printed equations' reading).
    pub thrust_reaction: String,
}

/// `[pack]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PackToml {
    /// Each tube's offset across the guide, in firing order, m.
    pub tubes_across_m: Vec<f64>,
    /// The fire control's least interval between ignitions, s.
    pub salvo_interval_s: f64,
}

/// `[isolation]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IsolationToml {
    /// `"passive"`, `"active"` or `"off-faulted"`.
    pub mode: IsolationModeName,
    /// `k_s11 = k_s12` (both devices alike; per device by command).
    pub carrier_gain: f64,
    /// `k_s21 = k_s22`.
    pub platform_gain: f64,
    /// The servo's lag, s (0: ideal).
    pub servo_time_constant_s: f64,
    /// Its stroke either way, m.
    pub servo_stroke_m: f64,
    /// Its rate limit, m/s.
    pub servo_rate_m_s: f64,
}

/// A mode's name in the TOML.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum IsolationModeName {
    /// Passive.
    Passive,
    /// Active.
    Active,
    /// The servos stuck.
    OffFaulted,
}

/// `[carrier]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CarrierToml {
    /// `"standing"`, `"harmonic"` or `"road"`.
    pub input: String,
    /// The carrier's motion fades in over this long from the run's start
    /// (or a reset), s.
    pub fade_in_s: f64,
    /// Harmonic: heave amplitude, m.
    pub heave_m: f64,
    /// Harmonic: pitch amplitude, rad.
    pub pitch_rad: f64,
    /// Harmonic: Hz.
    pub frequency_hz: f64,
    /// Harmonic: the pitch's phase after the heave's, degrees.
    pub pitch_phase_deg: f64,
    /// Road: ISO 8608 class, `"A"` … `"H"`.
    pub road_class: String,
    /// Road: speed, m/s.
    pub speed_m_s: f64,
    /// Road: the generator's seed.
    pub road_seed: u64,
    /// Road: its period, m.
    pub road_length_m: f64,
    /// The vehicle: sprung mass, kg.
    pub vehicle_mass_kg: f64,
    /// Pitch inertia, kg·m².
    pub vehicle_pitch_inertia_kg_m2: f64,
    /// Axles from its centre of mass (front, rear), m.
    pub axle_m: [f64; 2],
    /// Suspension per axle, N/m.
    pub suspension_stiffness_n_per_m: [f64; 2],
    /// Suspension per axle, N·s/m.
    pub suspension_damping_n_s_per_m: [f64; 2],
}

/// `[study]`: how `launchsim sweep` flies a case's rocket.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudyToml {
    /// `"model"`: from the model's exit; `"prescribed"`: the model's exit
    /// speed and place with the elevation and pitch rate below (seed 004's
    /// Figs. 11-12: the flight's sensitivity to its initial conditions).
    pub exit: String,
    /// Prescribed exit elevation, degrees.
    pub exit_elevation_deg: f64,
    /// Prescribed exit pitch rate, rad/s (negative: nose down).
    pub exit_pitch_rate_rad_s: f64,
}

/// The `ww4` profile.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ww4Profile {
    /// Always `"ww4"`.
    pub model: String,
    /// One line on what it is.
    pub description: String,
    /// Executive settings.
    pub sim: SimSettings,
    /// The sub-step.
    pub integration: Integration,
    /// The platform.
    pub platform: PlatformToml,
    /// Its mounts.
    pub mounts: MountsToml,
    /// The guide.
    pub guide: GuideToml,
    /// The rocket.
    pub rocket: RocketToml,
    /// The pack.
    pub pack: PackToml,
    /// The vibro-isolation.
    pub isolation: IsolationToml,
    /// The carrier.
    pub carrier: CarrierToml,
    /// The sweep's case.
    pub study: StudyToml,
    /// Salvos (`[[program]]`).
    #[serde(default, rename = "program")]
    pub programs: Vec<crate::program::ProgramSpec>,
}

impl From<IsolationModeName> for IsolationMode {
    fn from(m: IsolationModeName) -> Self {
        match m {
            IsolationModeName::Passive => Self::Passive,
            IsolationModeName::Active => Self::Active,
            IsolationModeName::OffFaulted => Self::OffFaulted,
        }
    }
}

impl Ww4Profile {
    fn thrust(&self) -> Option<ThrustReaction> {
        match self.rocket.thrust_reaction.as_str() {
            "rocket" => Some(ThrustReaction::Rocket),
            "guide" => Some(ThrustReaction::Guide),
            _ => None,
        }
    }

    /// The gains of the profile.
    pub fn gains(&self) -> [Gains; 2] {
        let i = &self.isolation;
        [Gains {
            carrier: i.carrier_gain,
            platform: i.platform_gain,
        }; 2]
    }

    fn carrier_input(&self, dt_s: f64) -> Option<CarrierInput> {
        let c = &self.carrier;
        Some(match c.input.as_str() {
            "standing" => CarrierInput::Standing,
            "harmonic" => CarrierInput::Harmonic {
                heave_m: c.heave_m,
                pitch_rad: c.pitch_rad,
                frequency_hz: c.frequency_hz,
                pitch_phase_rad: c.pitch_phase_deg.to_radians(),
            },
            "road" => {
                let mut chars = c.road_class.chars();
                let class = chars.next().filter(|_| chars.next().is_none())?;
                let car = HalfCar {
                    mass_kg: c.vehicle_mass_kg,
                    pitch_inertia_kg_m2: c.vehicle_pitch_inertia_kg_m2,
                    axle_m: c.axle_m,
                    stiffness_n_per_m: c.suspension_stiffness_n_per_m,
                    damping_n_s_per_m: c.suspension_damping_n_s_per_m,
                };
                CarrierInput::Road(Box::new(RoadTable::new(
                    iso8608_gd0_m3(class)?,
                    c.road_length_m,
                    c.road_seed,
                    c.speed_m_s,
                    &car,
                    dt_s,
                )))
            }
            _ => return None,
        })
    }

    /// The rocket.
    pub fn rocket_params(&self) -> RocketParams {
        let r = &self.rocket;
        RocketParams {
            mass_kg: r.mass_kg,
            propellant_kg: r.propellant_kg,
            burn_time_s: r.burn_time_s,
            rise_s: r.thrust_rise_s,
            exhaust_velocity_m_s: r.exhaust_velocity_m_s,
            diameter_m: r.diameter_m,
            length_m: r.length_m,
            spin_at_burnout_rev_s: r.spin_at_burnout_rev_s,
            detent_n: r.detent_n,
            travel_m: r.travel_m,
        }
    }

    /// The system's parameters (the profile validated).
    pub fn params(&self, dt_ns: u64) -> Option<Ww4Params> {
        let (pl, m, g, r, i) = (
            &self.platform,
            &self.mounts,
            &self.guide,
            &self.rocket,
            &self.isolation,
        );
        let mut across = [0.0; MAX_TUBES];
        let tubes = self.pack.tubes_across_m.len().min(MAX_TUBES);
        across[..tubes].copy_from_slice(&self.pack.tubes_across_m[..tubes]);
        Some(Ww4Params {
            launcher: LauncherParams {
                platform_kg: pl.mass_kg,
                platform_inertia_kg_m2: pl.pitch_inertia_kg_m2,
                mounts: std::array::from_fn(|k| MountParams {
                    x_m: m.x_m[k],
                    stiffness_n_per_m: m.stiffness_n_per_m[k],
                    damping_n_s_per_m: m.damping_n_s_per_m[k],
                }),
                stops: m.stops(),
                pivot_m: pl.pivot_m,
                guide_kg: g.mass_kg,
                guide_inertia_kg_m2: g.pitch_inertia_kg_m2,
                guide_cg_m: g.cg_m,
                joint_stiffness_n_m_per_rad: g.joint_stiffness_n_m_per_rad,
                joint_damping_n_m_s_per_rad: g.joint_damping_n_m_s_per_rad,
                elevation_rad: g.elevation_deg.to_radians(),
                gravity_m_per_s2: 9.80665,
                thrust: self.thrust()?,
            },
            rocket: self.rocket_params(),
            servo: ServoParams {
                time_constant_s: i.servo_time_constant_s,
                stroke_m: i.servo_stroke_m,
                rate_m_s: i.servo_rate_m_s,
            },
            gains: self.gains(),
            mode: i.mode.into(),
            carrier: self.carrier_input(dt_ns as f64 * 1e-9)?,
            mounts_on_carrier_m: m.on_carrier_m,
            carrier_fade_s: self.carrier.fade_in_s,
            rest_along_m: r.rest_along_m,
            tubes_across_m: across,
            tubes,
        })
    }

    /// The system the mounts' loop is checked on: the profile's with the
    /// carrier standing (the loop's stability is the system's, not the
    /// input's; a moving carrier at rest would also saturate the servos'
    /// rate and hide their lag from the linearisation).
    pub fn stability_system(&self) -> Result<System, String> {
        let mut p = self
            .params(self.sim.dt_ns)
            .ok_or_else(|| "the profile could not be built".to_string())?;
        p.carrier = CarrierInput::Standing;
        System::new(p)
    }

    /// The model for ticks of `dt_ns` (the profile validated).
    pub fn build(&self, dt_ns: u64) -> Result<Ww4Model, String> {
        let p = self
            .params(dt_ns)
            .ok_or_else(|| "the profile was not validated".to_string())?;
        let sys = System::new(p)?;
        Ok(Ww4Model::new(
            sys,
            dt_ns,
            (self.integration.step_us * 1e-6).min(dt_ns as f64 * 1e-9),
            self.pack.salvo_interval_s,
            self.guide.pivot_height_m,
        ))
    }

    /// The model's RK4 sub-step.
    pub fn rk4_step(&self) -> crate::integrable::Rk4Step {
        crate::integrable::Rk4Step {
            h_s: (self.integration.step_us * 1e-6).min(self.sim.dt_ns as f64 * 1e-9),
            key: "integration.step_us",
            shown: format!("{} µs", self.integration.step_us),
            makers: "mounts.stiffness_n_per_m, mounts.damping_n_s_per_m, guide.joint_stiffness_n_m_per_rad, guide.joint_damping_n_m_s_per_rad, platform.mass_kg, platform.pitch_inertia_kg_m2, guide.mass_kg, guide.pitch_inertia_kg_m2, isolation.platform_gain",
        }
    }

    /// Refuses, naming the file and the key, what the model cannot run
    /// beyond each key's range ([`KEYS`]): what keys decide together, and
    /// what only the built system can tell.
    pub fn validate(&self, file: &str) -> Result<(), ProfileError> {
        let invalid = |key: &str, value: String, why: &str| ProfileError::Invalid {
            file: file.to_string(),
            key: key.to_string(),
            value,
            why: why.to_string(),
        };
        let (m, r, i) = (&self.mounts, &self.rocket, &self.isolation);
        let dt_us = self.sim.dt_ns as f64 / 1e3;
        if self.integration.step_us > dt_us {
            return Err(invalid(
                "integration.step_us",
                format!("{} µs", self.integration.step_us),
                &format!("at most the tick ({dt_us} µs)"),
            ));
        }
        if r.propellant_kg >= r.mass_kg {
            return Err(invalid(
                "rocket.propellant_kg",
                format!("{} kg", r.propellant_kg),
                "must be less than rocket.mass_kg (the case and warhead remain)",
            ));
        }
        if r.thrust_rise_s >= r.burn_time_s {
            return Err(invalid(
                "rocket.thrust_rise_s",
                format!("{} s", r.thrust_rise_s),
                "must be shorter than rocket.burn_time_s",
            ));
        }
        if (m.x_m[0] - m.x_m[1]).abs() < 0.05 {
            return Err(invalid(
                "mounts.x_m",
                format!("{:?} m", m.x_m),
                "the two mounts must stand at least 0.05 m apart (they carry the platform's pitch)",
            ));
        }
        if self.thrust().is_none() {
            return Err(invalid(
                "rocket.thrust_reaction",
                format!("\"{}\"", r.thrust_reaction),
                "\"rocket\" (thrust on the rocket alone) or \"guide\" (the printed equations: the guide takes its reaction)",
            ));
        }
        if i.servo_stroke_m > m.travel_m {
            return Err(invalid(
                "isolation.servo_stroke_m",
                format!("{} m", i.servo_stroke_m),
                &format!(
                    "a stroke beyond the mounts' travel (mounts.travel_m = {} m) would bottom the element",
                    m.travel_m
                ),
            ));
        }
        // A mount on its end stop (not in the linearisation, which the
        // step's check uses: `crate::integrable`) carries about half the
        // platform and the guide.
        let stops = m.stops();
        let lambda = crate::integrable::contact_rate(
            stops.stiffness_n_per_m + m.stiffness_n_per_m[0].max(m.stiffness_n_per_m[1]),
            stops.damping_n_s_per_m,
            0.5 * (self.platform.mass_kg + self.guide.mass_kg),
        );
        let h = self.rk4_step().h_s;
        if lambda * h > crate::integrable::RK4_LIMIT {
            return Err(invalid(
                "integration.step_us",
                format!("{} µs", self.integration.step_us),
                &format!(
                    "a mount on its end stop (mounts.stop_stiffness_n_per_m, mounts.stop_damping_n_s_per_m, on about half of platform.mass_kg and guide.mass_kg) moves at |λ| ≈ {lambda:.0} 1/s: RK4 needs a step of at most {:.1} µs (|λ|·h ≤ {})",
                    crate::integrable::RK4_LIMIT / lambda * 1e6,
                    crate::integrable::RK4_LIMIT
                ),
            ));
        }
        let car = &self.carrier;
        if car.axle_m[0] <= car.axle_m[1] {
            return Err(invalid(
                "carrier.axle_m",
                format!("{:?} m", car.axle_m),
                "the front axle must be ahead of the rear one",
            ));
        }
        // What only the built system can tell: it stands, and the loop of
        // the profile's gains is stable and settles with its limits
        // (checked active whatever the starting mode: a command may switch
        // to it).
        let sys = self
            .stability_system()
            .map_err(|e| invalid("mounts.x_m", format!("{:?}", m.x_m), &e))?;
        stability::check_gains(&sys, self.gains(), self.pack.salvo_interval_s).map_err(|e| {
            invalid(
                "isolation.platform_gain",
                i.platform_gain.to_string(),
                &format!(
                    "{e} (the loop of the mounts, mounts.stiffness_n_per_m, mounts.damping_n_s_per_m, mounts.travel_m, the servo, isolation.servo_time_constant_s, isolation.servo_rate_m_s, isolation.servo_stroke_m, and these gains)"
                ),
            )
        })?;
        Ok(())
    }
}
