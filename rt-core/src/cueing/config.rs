//! The platform's configuration (geometry, limits, washout, tilt, safety),
//! its states, commands and refusals, the stage's statistics, and the
//! configuration's own error.

use super::filter::Lti;
use super::gate::{ActuatorLimits, AxisLimits};
use super::geometry::Geometry;

/// Degrees of freedom in order: surge, sway, heave, roll, pitch, yaw.
pub const DOF_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

/// A high-pass channel: order 2 (`s²/(s²+2ζωs+ω²)`) or, translational
/// only, order 3 (times `s/(s+ω_b)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HighPass {
    /// 2 or 3.
    pub order: u8,
    /// Corner ω, rad/s.
    pub omega: f64,
    /// Damping ζ.
    pub zeta: f64,
    /// First-order corner ω_b, rad/s (order 3).
    pub omega_b: f64,
}

/// Tilt coordination.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tilt {
    /// Low-pass corner, rad/s.
    pub omega: f64,
    /// Low-pass damping.
    pub zeta: f64,
    /// Scale of the specific force rendered by tilt.
    pub scale: f64,
    /// Tilt rate limit (perception threshold), rad/s.
    pub rate_limit_rad_s: f64,
    /// Largest tilt angle, rad.
    pub max_rad: f64,
}

/// A validated platform profile, in numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct PlatformConfig {
    /// Profile name.
    pub name: String,
    /// Joint coordinates.
    pub geometry: Geometry,
    /// Actuator stroke and rate limits.
    pub actuators: ActuatorLimits,
    /// Stroke kept free at both ends by the combined-pose check, m.
    pub stroke_margin_m: f64,
    /// Per-DOF limits in [`DOF_NAMES`] order (m, rad).
    pub dof: [AxisLimits; 6],
    /// Heave of the park pose relative to neutral, m (< 0).
    pub park_heave_m: f64,
    /// Longest time from a park or e-stop command to parked, s (the loader
    /// proves it: `validate`).
    pub park_time_s: f64,
    /// Engage and park's descent last at least this long (gentle
    /// S-curves); an e-stop's descent is as fast as its share allows, s.
    pub ramp_s: f64,
    /// Invalid or missing motion input for this long parks the platform, s.
    pub watchdog_s: f64,
    /// Bandwidth of the gate's tracking, rad/s.
    pub gate_bandwidth_rad_s: f64,
    /// 0 = truck body drives the platform, 1 = launcher, between = blend.
    pub launcher_weight: f64,
    /// Cueing point relative to the truck body's reference point, m (vehicle frame).
    pub point_from_truck_m: [f64; 3],
    /// Cueing point relative to the launcher's reference point, m.
    pub point_from_launcher_m: [f64; 3],
    /// Scale of the specific force per translational DOF.
    pub scale_translation: [f64; 3],
    /// Scale of the angular acceleration per rotational DOF.
    pub scale_rotation: [f64; 3],
    /// Translational high-pass per axis.
    pub translation_hp: [HighPass; 3],
    /// Rotational high-pass per axis.
    pub rotation_hp: [HighPass; 3],
    /// Tilt coordination.
    pub tilt: Tilt,
    /// After each launch the tilt channel holds for this long, s.
    pub onset_s: f64,
    /// Scaled specific force is clipped to this before the filters, m/s².
    pub input_limit_m_s2: f64,
    /// Scaled angular acceleration is clipped to this, rad/s².
    pub input_limit_rad_s2: f64,
    /// A second-order low-pass (ζ 0.707, unit gain) at this angular
    /// frequency on every scaled, clipped input before the washout, rad/s;
    /// `None`: none. For impulsive motion (an automatic weapon's blows):
    /// the platform renders the band below it instead of the gate's jerk
    /// limit cutting a millisecond spike.
    pub prefilter_rad_s: Option<f64>,
}

/// A platform profile that cannot be used: the key and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct PlatformError {
    /// Dotted key in the profile.
    pub key: String,
    /// What is wrong, with the values.
    pub message: String,
}

pub(super) fn err(key: impl Into<String>, message: impl Into<String>) -> PlatformError {
    PlatformError {
        key: key.into(),
        message: message.into(),
    }
}

/// Platform operating state (in [`crate::frame::PlatformSetpoint::state`]);
/// what each promises is in the `stage` module's documentation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum PlatformState {
    /// At the park pose; motion ignored.
    Parked = 0,
    /// Moving to neutral; filters running.
    Engaging = 1,
    /// Following the cueing.
    Active = 2,
    /// Moving to neutral, then down to park.
    Parking = 3,
    /// Like parking, commanded by e-stop: engage is refused until parked.
    EStop = 4,
}

impl PlatformState {
    /// The name of a state code ([`PlatformSetpoint::state`]).
    pub fn name_of(code: u32) -> &'static str {
        ["parked", "engaging", "active", "parking", "e-stop"]
            .get(code as usize)
            .copied()
            .unwrap_or("unknown")
    }
}

/// Commands for the platform.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlatformCommand {
    /// Parked → engaging → active.
    Engage,
    /// Engaging or active → parking → parked.
    Park,
    /// Anything but parked → e-stop → parked; engage refused until parked.
    EStop,
}

/// Why the platform refused a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlatformRefusal {
    /// Engage during an e-stop.
    EStopActive,
    /// Engage during a park (it finishes first).
    Parking,
    /// Engage while the motion input is invalid.
    InputFault,
    /// The run has no platform.
    NoPlatform,
    /// An output's controller is not ready or has faulted
    /// ([`super::interlock`]).
    Output {
        /// Index of the output.
        output: u8,
        /// It faulted (rather than not being ready yet).
        fault: bool,
        /// Why.
        cause: super::interlock::OutputCause,
    },
}

impl std::fmt::Display for PlatformRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Self::Output {
            output,
            fault,
            cause,
        } = self
        {
            let what = if *fault { "faulted" } else { "not ready" };
            return write!(
                f,
                "output {}'s controller {what} ({}): engage once it is healthy",
                u32::from(*output) + 1,
                cause.text()
            );
        }
        f.write_str(match self {
            Self::EStopActive => "e-stop in progress: engage once parked",
            Self::Parking => "park in progress: engage once parked",
            Self::InputFault => "motion input is invalid",
            Self::NoPlatform => "this run has no motion platform",
            Self::Output { .. } => "",
        })
    }
}

/// Counters of the cueing stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CueingStats {
    /// Ticks in which the gate limited the motion.
    pub limited_ticks: u64,
    /// Ticks with invalid (non-finite) motion input.
    pub input_faults: u64,
    /// Times the watchdog parked the platform.
    pub watchdog_parks: u64,
    /// Ticks whose step rested on the load-time actuator-rate check and
    /// broke an actuator rate, or a way down that could not be certified
    /// (never seen; an ERROR on /diagnostics).
    pub unproven: u64,
    /// Engages the gate stopped because a planned state was not accepted
    /// (never seen: the engage plan is gentle).
    pub plan_refusals: u64,
    /// Parks and e-stops completed.
    pub parks: u64,
    /// The longest of them from its command to parked, ticks.
    pub longest_park_ticks: u64,
}

impl PlatformConfig {
    /// The washout filter of one channel; `key` is its table
    /// (`washout.roll`). Orders and ranges are checked before
    /// (`validate`); what can fail here is the discretisation.
    pub(super) fn high_pass(
        &self,
        hp: &HighPass,
        rotational: bool,
        dt: f64,
        key: &str,
    ) -> Result<Lti, PlatformError> {
        let f = match (hp.order, rotational) {
            (3, false) => Lti::high_pass_3(hp.omega, hp.zeta, hp.omega_b, dt),
            (2, _) => Lti::high_pass_2(hp.omega, hp.zeta, dt),
            (o, _) => {
                return Err(err(
                    format!("{key}.order"),
                    format!("must be 2 (or 3, translational), got {o}"),
                ));
            }
        };
        f.ok_or_else(|| {
            err(
                format!("{key}.omega_rad_s"),
                format!(
                    "the high-pass ({} rad/s, zeta {}) cannot be discretised at this tick",
                    super::show::show(hp.omega),
                    super::show::show(hp.zeta)
                ),
            )
        })
    }
}
