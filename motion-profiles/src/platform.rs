//! Motion-platform profiles (`platforms/*.toml`): a 6-DOF Stewart platform
//! (joint coordinates, actuator stroke and rates, per-DOF limits, park pose,
//! safety times) and its cueing settings (which body drives it, the cueing
//! point, scales, washout and tilt coordination). Parsing is strict
//! (`deny_unknown_fields`); the numbers are then checked by
//! [`rt_core::cueing::PlatformConfig::validate`] — reachable neutral and
//! park poses, consistent limits, a non-singular geometry, filters that
//! discretise, a park time the limits can meet — and every error names the
//! file and the key.

use rt_core::cueing::{ActuatorLimits, AxisLimits, Geometry, HighPass, PlatformConfig, Tilt};
use serde::Deserialize;

use crate::check::{ProfileError, parse_as};

/// The bundled platform profiles: (name, TOML text).
pub const BUNDLED_PLATFORMS: &[(&str, &str)] = &[
    (
        "hexapod-6dof",
        include_str!("../platforms/hexapod-6dof.toml"),
    ),
    (
        "hexapod-6dof-gunner",
        include_str!("../platforms/hexapod-6dof-gunner.toml"),
    ),
];

/// The `--platform` value that picks the profile's own station
/// ([`crate::Profile::station_platform`]).
pub const AUTO_PLATFORM: &str = "auto";

/// The platform used when none is named.
pub const DEFAULT_PLATFORM: &str = "hexapod-6dof";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    #[serde(default)]
    description: String,
    geometry: GeometryToml,
    actuators: ActuatorsToml,
    limits: LimitsToml,
    safety: SafetyToml,
    gate: GateToml,
    cueing: CueingToml,
    washout: WashoutToml,
    tilt: TiltToml,
    /// Outputs to platform controllers (issue 18), by name.
    #[serde(default)]
    output: crate::output::OutputSection,
}

#[derive(Deserialize)]
#[allow(clippy::large_enum_variant)] // parsed once at load
#[serde(deny_unknown_fields, tag = "layout", rename_all = "lowercase")]
enum GeometryToml {
    /// Pairs of joints on two circles (the usual 6-6 hexapod).
    Symmetric {
        base_radius_m: f64,
        top_radius_m: f64,
        base_pair_angle_rad: f64,
        top_pair_angle_rad: f64,
        neutral_height_m: f64,
    },
    /// Explicit joint centres.
    Joints {
        base_joints_m: [[f64; 3]; 6],
        top_joints_m: [[f64; 3]; 6],
        neutral_height_m: f64,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ActuatorsToml {
    min_length_m: f64,
    max_length_m: f64,
    velocity_m_s: f64,
    acceleration_m_s2: f64,
    jerk_m_s3: f64,
    stroke_margin_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Linear {
    min_m: f64,
    max_m: f64,
    velocity_m_s: f64,
    acceleration_m_s2: f64,
    jerk_m_s3: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Angular {
    min_deg: f64,
    max_deg: f64,
    velocity_deg_s: f64,
    acceleration_deg_s2: f64,
    jerk_deg_s3: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsToml {
    surge: Linear,
    sway: Linear,
    heave: Linear,
    roll: Angular,
    pitch: Angular,
    yaw: Angular,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SafetyToml {
    park_heave_m: f64,
    park_time_s: f64,
    ramp_s: f64,
    watchdog_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GateToml {
    bandwidth_rad_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum Source {
    Truck,
    Launcher,
    Blend,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CueingToml {
    source: Source,
    #[serde(default)]
    launcher_weight: Option<f64>,
    point_from_truck_m: [f64; 3],
    point_from_launcher_m: [f64; 3],
    onset_s: f64,
    input_limit_m_s2: f64,
    input_limit_deg_s2: f64,
    #[serde(default)]
    prefilter_hz: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Channel {
    scale: f64,
    order: u8,
    omega_rad_s: f64,
    zeta: f64,
    #[serde(default)]
    omega_b_rad_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WashoutToml {
    surge: Channel,
    sway: Channel,
    heave: Channel,
    roll: Channel,
    pitch: Channel,
    yaw: Channel,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TiltToml {
    scale: f64,
    omega_rad_s: f64,
    zeta: f64,
    rate_limit_deg_s: f64,
    max_deg: f64,
}

/// A loaded, validated platform profile.
#[derive(Clone, Debug, PartialEq)]
pub struct PlatformProfile {
    /// Bundled name or path.
    pub source: String,
    /// The TOML text (recorded with every run).
    pub text: String,
    /// One-line description.
    pub description: String,
    /// The numbers, validated for the tick it was loaded for.
    pub config: PlatformConfig,
    /// Its `[output.NAME]` tables (checked when the run starts them).
    pub outputs: crate::output::OutputSection,
}

fn lin(l: &Linear) -> AxisLimits {
    AxisLimits {
        min: l.min_m,
        max: l.max_m,
        velocity: l.velocity_m_s,
        acceleration: l.acceleration_m_s2,
        jerk: l.jerk_m_s3,
    }
}

fn ang(l: &Angular) -> AxisLimits {
    AxisLimits {
        min: l.min_deg.to_radians(),
        max: l.max_deg.to_radians(),
        velocity: l.velocity_deg_s.to_radians(),
        acceleration: l.acceleration_deg_s2.to_radians(),
        jerk: l.jerk_deg_s3.to_radians(),
    }
}

fn hp(c: &Channel) -> HighPass {
    HighPass {
        order: c.order,
        omega: c.omega_rad_s,
        zeta: c.zeta,
        omega_b: c.omega_b_rad_s,
    }
}

/// Loads a bundled platform by name or a file by path and validates it for
/// ticks of `dt_ns`.
pub fn load_platform(spec: &str, dt_ns: u64) -> Result<PlatformProfile, ProfileError> {
    if let Some((name, text)) = BUNDLED_PLATFORMS.iter().find(|(n, _)| *n == spec) {
        return platform_from_text(&format!("<bundled platform {name}>"), text, dt_ns);
    }
    let text = crate::check::read_spec(spec, "platform", BUNDLED_PLATFORMS)?;
    platform_from_text(spec, &text, dt_ns)
}

/// Parses and validates a platform profile; `file` names it in errors.
pub fn platform_from_text(
    file: &str,
    text: &str,
    dt_ns: u64,
) -> Result<PlatformProfile, ProfileError> {
    // The keys' table first (a wrong type inside the tagged [geometry] is
    // then named by its key), then the strict parse.
    let table: toml::Table = parse_as(file, text)?;
    crate::keys::validate(file, &table, crate::platform_keys::keys())?;
    let f: File = parse_as(file, text)?;
    let bad = |key: &str, message: String| ProfileError::Platform {
        file: file.to_string(),
        key: key.to_string(),
        message,
    };
    let geometry = match f.geometry {
        GeometryToml::Symmetric {
            base_radius_m,
            top_radius_m,
            base_pair_angle_rad,
            top_pair_angle_rad,
            neutral_height_m,
        } => Geometry::symmetric(
            base_radius_m,
            top_radius_m,
            base_pair_angle_rad,
            top_pair_angle_rad,
            neutral_height_m,
        ),
        GeometryToml::Joints {
            base_joints_m,
            top_joints_m,
            neutral_height_m,
        } => Geometry {
            base_m: base_joints_m,
            top_m: top_joints_m,
            neutral_height_m,
        },
    };
    let launcher_weight = match (f.cueing.source, f.cueing.launcher_weight) {
        (Source::Truck, None) => 0.0,
        (Source::Launcher, None) => 1.0,
        (Source::Blend, Some(w)) => w,
        (Source::Blend, None) => {
            return Err(bad(
                "cueing.launcher_weight",
                "source = \"blend\" needs launcher_weight in [0, 1]".into(),
            ));
        }
        (_, Some(_)) => {
            return Err(bad(
                "cueing.launcher_weight",
                "only meaningful with source = \"blend\"".into(),
            ));
        }
    };
    let a = &f.actuators;
    let l = &f.limits;
    let w = &f.washout;
    let config = PlatformConfig {
        name: f.name,
        geometry,
        actuators: ActuatorLimits {
            min_length_m: a.min_length_m,
            max_length_m: a.max_length_m,
            velocity: a.velocity_m_s,
            acceleration: a.acceleration_m_s2,
            jerk: a.jerk_m_s3,
        },
        stroke_margin_m: a.stroke_margin_m,
        dof: [
            lin(&l.surge),
            lin(&l.sway),
            lin(&l.heave),
            ang(&l.roll),
            ang(&l.pitch),
            ang(&l.yaw),
        ],
        park_heave_m: f.safety.park_heave_m,
        park_time_s: f.safety.park_time_s,
        ramp_s: f.safety.ramp_s,
        watchdog_s: f.safety.watchdog_s,
        gate_bandwidth_rad_s: f.gate.bandwidth_rad_s,
        launcher_weight,
        point_from_truck_m: f.cueing.point_from_truck_m,
        point_from_launcher_m: f.cueing.point_from_launcher_m,
        scale_translation: [w.surge.scale, w.sway.scale, w.heave.scale],
        scale_rotation: [w.roll.scale, w.pitch.scale, w.yaw.scale],
        translation_hp: [hp(&w.surge), hp(&w.sway), hp(&w.heave)],
        rotation_hp: [hp(&w.roll), hp(&w.pitch), hp(&w.yaw)],
        tilt: Tilt {
            omega: f.tilt.omega_rad_s,
            zeta: f.tilt.zeta,
            scale: f.tilt.scale,
            rate_limit_rad_s: f.tilt.rate_limit_deg_s.to_radians(),
            max_rad: f.tilt.max_deg.to_radians(),
        },
        onset_s: f.cueing.onset_s,
        input_limit_m_s2: f.cueing.input_limit_m_s2,
        input_limit_rad_s2: f.cueing.input_limit_deg_s2.to_radians(),
        prefilter_rad_s: f.cueing.prefilter_hz.map(|hz| hz * std::f64::consts::TAU),
    };
    config
        .validate(dt_ns as f64 * 1e-9)
        .map_err(|e| bad(&e.key, e.message))?;
    Ok(PlatformProfile {
        source: file.to_string(),
        text: text.to_string(),
        description: f.description,
        config,
        outputs: f.output,
    })
}
