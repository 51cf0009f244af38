//! Load-time checks of a platform profile and the time bounds of its park
//! and e-stop: what cannot be proven here is refused here.
//!
//! Every error names the profile key as the file writes it
//! (`limits.roll.velocity_deg_s`) and shows values in the file's units.
//! Cheap range checks come first, so an absurd value is refused at once;
//! then the derived ones: reachable neutral and park poses, a non-singular
//! geometry, actuators fast enough for the DOF limits, filters that
//! discretise, and the bounds.
//!
//! The bounds ([`PlatformBounds`]), in ticks, from any state the gate can be
//! in (`super::gate` module doc: every accepted state can be braked to rest
//! and then moved down to park along a certified line):
//! - brake to rest: the slowest axis's brake bound plus its settling
//!   (measured from the worst states the limits allow, enforced on every
//!   accepted state);
//! - soft stop (park): the slowest axis's soft-stop bound (measured; the park
//!   switches to the brake at that deadline);
//! - descent: the straight move from the farthest corner of the DOF box to
//!   park, fast (e-stop) or gentle and at least `ramp_s` (park); a move's
//!   duration grows with every distance (`super::plan`), so the corner
//!   bounds every descent;
//! - park = soft stop + brake to rest + gentle descent; e-stop = the larger
//!   of brake to rest + fast descent and a gentle descent already under way
//!   (an e-stop during a park's descent keeps it), each plus the ticks of
//!   their transitions.
//!
//! `safety.park_time_s` must cover both.

use super::config::{DOF_NAMES, PlatformConfig, PlatformError, err};
use super::gate::{Gate, LONGEST_STOP_S, StopBounds};
use super::geometry::Pose;
use super::plan::{self, Share};
use crate::cueing::filter::Lti;

/// Share of the limits the gentle moves (engage, park's descent) may use:
/// full velocity (not felt), a tenth of the acceleration and a fiftieth of
/// the jerk limit (assumed: comfortable for riders; the bundled platform's
/// 0.175 m engage then peaks at 0.20 m/s², like the 2 s raised cosine it
/// replaced), scaled down further if the actuators need it.
pub const GENTLE: Share = Share {
    v: 0.95,
    a: 0.1,
    j: 0.02,
};
/// Share of the limits an e-stop's descent may use (assumed: full velocity,
/// half the acceleration, a quarter of the jerk: fast without slamming),
/// scaled down further if the actuators need it.
pub const FAST: Share = Share {
    v: 0.95,
    a: 0.5,
    j: 0.25,
};

/// What a validated platform promises, for the tick it was validated for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformBounds {
    /// The tick, s.
    pub dt_s: f64,
    /// Share of the limits of gentle moves (engage, park), after fitting to
    /// the actuators.
    pub gentle: Share,
    /// Share of the limits of an e-stop's descent.
    pub fast: Share,
    /// Per axis, the measured stop bounds.
    pub axes: [StopBounds; 6],
    /// `safety.ramp_s` in ticks (rounded up): the least duration of the
    /// gentle moves.
    pub ramp_ticks: u64,
    /// The engage move (park to neutral).
    pub engage: plan::Profile,
    /// Brake from any accepted state to rest, ticks.
    pub brake_ticks: u64,
    /// A park's soft stop, ticks (its deadline).
    pub soft_ticks: u64,
    /// The longest fast descent, ticks.
    pub fast_descent_ticks: u64,
    /// The longest gentle descent, ticks.
    pub gentle_descent_ticks: u64,
    /// From a park command to parked, at most, ticks.
    pub park_ticks: u64,
    /// From an e-stop command to parked, at most, ticks.
    pub estop_ticks: u64,
}

impl PlatformBounds {
    /// From a park command to parked, at most, s.
    pub fn park_s(&self) -> f64 {
        self.park_ticks as f64 * self.dt_s
    }

    /// From an e-stop command to parked, at most, s.
    pub fn estop_s(&self) -> f64 {
        self.estop_ticks as f64 * self.dt_s
    }

    /// Engage, park to neutral, ticks.
    pub fn engage_ticks(&self) -> u64 {
        self.engage.ticks()
    }

    /// Engage, park to neutral, s.
    pub fn engage_s(&self) -> f64 {
        self.engage_ticks() as f64 * self.dt_s
    }

    /// The promises in two lines, for reports.
    pub fn describe(&self, park_time_s: f64) -> String {
        let s = |t: u64| show((t as f64 * self.dt_s * 1e3).round() / 1e3);
        format!(
            "safety: park ≤ {} s and e-stop ≤ {} s from any state to parked (park_time_s {} s); engage {} s\n\
             stops: soft stop ≤ {} s, brake to rest ≤ {} s, longest descent {} s gentle / {} s fast; planned moves use v/a/j shares {}/{}/{} (gentle) and {}/{}/{} (fast) of the limits",
            s(self.park_ticks),
            s(self.estop_ticks),
            show(park_time_s),
            s(self.engage_ticks()),
            s(self.soft_ticks),
            s(self.brake_ticks),
            s(self.gentle_descent_ticks),
            s(self.fast_descent_ticks),
            show((self.gentle.v * 1e3).round() / 1e3),
            show((self.gentle.a * 1e3).round() / 1e3),
            show((self.gentle.j * 1e3).round() / 1e3),
            show((self.fast.v * 1e3).round() / 1e3),
            show((self.fast.a * 1e3).round() / 1e3),
            show((self.fast.j * 1e3).round() / 1e3),
        )
    }
}

pub use super::show::show;

/// What a DOF limit is called in the profile file, with the file's unit.
#[derive(Clone, Copy)]
enum Field {
    Min,
    Max,
    Velocity,
    Acceleration,
    Jerk,
}

impl Field {
    fn key(self, i: usize) -> String {
        let lin = i < 3;
        let (name, unit) = match self {
            Field::Min => ("min", if lin { "m" } else { "deg" }),
            Field::Max => ("max", if lin { "m" } else { "deg" }),
            Field::Velocity => ("velocity", if lin { "m_s" } else { "deg_s" }),
            Field::Acceleration => ("acceleration", if lin { "m_s2" } else { "deg_s2" }),
            Field::Jerk => ("jerk", if lin { "m_s3" } else { "deg_s3" }),
        };
        format!("limits.{}.{name}_{unit}", DOF_NAMES[i])
    }

    /// `v` (m or rad based) in the file's unit, with the unit.
    fn show(self, i: usize, v: f64) -> String {
        let lin = i < 3;
        let (x, unit) = if lin {
            (
                v,
                match self {
                    Field::Min | Field::Max => "m",
                    Field::Velocity => "m/s",
                    Field::Acceleration => "m/s²",
                    Field::Jerk => "m/s³",
                },
            )
        } else {
            (
                v.to_degrees(),
                match self {
                    Field::Min | Field::Max => "°",
                    Field::Velocity => "°/s",
                    Field::Acceleration => "°/s²",
                    Field::Jerk => "°/s³",
                },
            )
        };
        format!("{} {unit}", show(x))
    }
}

/// Finite and within `[lo, hi]` (file units already), or an error naming it.
fn within(key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), PlatformError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(err(
            key,
            format!(
                "must lie in [{}, {}]{unit}, got {}{unit}",
                show(lo),
                show(hi),
                show(v)
            ),
        ))
    }
}

/// The keys a pose's actuator lengths come from, for refusals that follow
/// from them together.
const GEOMETRY_KEYS: &str = "the geometry: geometry.base_radius_m, geometry.top_radius_m, geometry.base_pair_angle_rad, geometry.top_pair_angle_rad (or geometry.base_joints_m, geometry.top_joints_m), geometry.neutral_height_m";
/// The keys of the usable stroke.
const STROKE_KEYS: &str =
    "the stroke: actuators.min_length_m, actuators.max_length_m, actuators.stroke_margin_m";

/// Finite, > 0 and at most `hi`, which other keys set (file units).
fn up_to(key: &str, v: f64, hi: f64, unit: &str) -> Result<(), PlatformError> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(err(
            key,
            format!("must lie in (0, {}]{unit}, got {}{unit}", show(hi), show(v)),
        ))
    }
}

/// Finite and > 0 (file units).
fn positive(key: &str, v: f64, unit: &str) -> Result<(), PlatformError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(err(
            key,
            format!("must be a finite number above 0, got {}{unit}", show(v)),
        ))
    }
}

impl PlatformConfig {
    /// Checks everything that can be checked at load (module doc) for the
    /// loop's tick `dt_s` and returns what park and e-stop promise.
    pub fn validate(&self, dt_s: f64) -> Result<PlatformBounds, PlatformError> {
        self.check(dt_s).map(|(b, _)| b)
    }

    /// [`PlatformConfig::validate`], and the gate it measured the bounds on
    /// (at rest at park).
    pub(crate) fn check(&self, dt_s: f64) -> Result<(PlatformBounds, Gate), PlatformError> {
        self.ranges(dt_s)?;
        self.derived(dt_s)?;
        self.bounds(dt_s)
    }

    /// What the gate's algorithms need of every number: finite, and the
    /// right sign (a profile's own ranges, in its file's units, are its
    /// key table's: `motion_profiles::platform_keys`, checked before this;
    /// these guard configurations built in code), and what keys decide
    /// together that the table cannot: the stroke against its margin, the
    /// park pose inside the heave range, a prefilter the tick can
    /// discretise, the tilt inside roll and pitch.
    fn ranges(&self, dt_s: f64) -> Result<(), PlatformError> {
        if !(dt_s.is_finite() && (1e-5..=0.05).contains(&dt_s)) {
            return Err(err(
                "tick",
                format!(
                    "the loop's tick {} s (--rate-hz, or the profile's sim.dt_ns) is outside [10 µs, 50 ms]",
                    show(dt_s)
                ),
            ));
        }
        let g = &self.geometry;
        for (k, joints) in [("base", &g.base_m), ("top", &g.top_m)] {
            if !joints.iter().flatten().all(|v| v.is_finite()) {
                return Err(err(
                    format!("geometry ({k} joints)"),
                    "joint coordinates must be finite",
                ));
            }
        }
        positive("geometry.neutral_height_m", g.neutral_height_m, " m")?;
        let a = &self.actuators;
        positive("actuators.min_length_m", a.min_length_m, " m")?;
        positive("actuators.max_length_m", a.max_length_m, " m")?;
        if a.max_length_m <= a.min_length_m {
            return Err(err(
                "actuators.max_length_m",
                format!(
                    "must be longer than min_length_m ({} m), got {} m",
                    show(a.min_length_m),
                    show(a.max_length_m)
                ),
            ));
        }
        positive("actuators.velocity_m_s", a.velocity, " m/s")?;
        positive("actuators.acceleration_m_s2", a.acceleration, " m/s²")?;
        positive("actuators.jerk_m_s3", a.jerk, " m/s³")?;
        let stroke = a.max_length_m - a.min_length_m;
        if !(self.stroke_margin_m.is_finite()
            && self.stroke_margin_m >= 0.0
            && self.stroke_margin_m < 0.25 * stroke)
        {
            return Err(err(
                "actuators.stroke_margin_m",
                format!(
                    "must lie in [0, {}) m (a quarter of the stroke), got {} m",
                    show(0.25 * stroke),
                    show(self.stroke_margin_m)
                ),
            ));
        }
        for (i, l) in self.dof.iter().enumerate() {
            // File units: m or degrees.
            let u = |v: f64| if i < 3 { v } else { v.to_degrees() };
            let unit = if i < 3 { " m" } else { "°" };
            within(&Field::Min.key(i), u(l.min), f64::MIN, 0.0, unit)?;
            within(&Field::Max.key(i), u(l.max), 0.0, f64::MAX, unit)?;
            positive(&Field::Velocity.key(i), u(l.velocity), "")?;
            positive(&Field::Acceleration.key(i), u(l.acceleration), "")?;
            positive(&Field::Jerk.key(i), u(l.jerk), "")?;
        }
        within(
            "safety.park_heave_m",
            self.park_heave_m,
            self.dof[2].min,
            -1e-3,
            " m",
        )
        .map_err(|e| {
            err(
                e.key,
                format!(
                    "{} (the heave range below neutral, limits.heave.min_m)",
                    e.message
                ),
            )
        })?;
        positive("safety.park_time_s", self.park_time_s, " s")?;
        positive("safety.ramp_s", self.ramp_s, " s")?;
        positive("safety.watchdog_s", self.watchdog_s, " s")?;
        positive("gate.bandwidth_rad_s", self.gate_bandwidth_rad_s, " rad/s")?;
        within("cueing.launcher_weight", self.launcher_weight, 0.0, 1.0, "")?;
        for (k, p) in [
            ("cueing.point_from_truck_m", &self.point_from_truck_m),
            ("cueing.point_from_launcher_m", &self.point_from_launcher_m),
        ] {
            if !p.iter().all(|v| v.is_finite()) {
                return Err(err(k, format!("each coordinate must be finite, got {p:?}")));
            }
        }
        within("cueing.onset_s", self.onset_s, 0.0, f64::MAX, " s")?;
        positive("cueing.input_limit_m_s2", self.input_limit_m_s2, " m/s²")?;
        positive(
            "cueing.input_limit_deg_s2",
            self.input_limit_rad_s2.to_degrees(),
            "°/s²",
        )?;
        if let Some(w) = self.prefilter_rad_s {
            // At least ten ticks a period: the discretised filter is the
            // continuous one's.
            let hz = w / std::f64::consts::TAU;
            within("cueing.prefilter_hz", hz, 0.1, 0.1 / dt_s, " Hz")?;
        }
        for i in 0..6 {
            let (scale, hp) = if i < 3 {
                (self.scale_translation[i], &self.translation_hp[i])
            } else {
                (self.scale_rotation[i - 3], &self.rotation_hp[i - 3])
            };
            let key = |f: &str| format!("washout.{}.{f}", DOF_NAMES[i]);
            // A negative scale flips the cue (a platform mounted facing
            // backwards); the gate keeps any scale safe.
            within(&key("scale"), scale, f64::MIN, f64::MAX, "")?;
            positive(&key("omega_rad_s"), hp.omega, " rad/s")?;
            positive(&key("zeta"), hp.zeta, "")?;
            match (hp.order, i >= 3) {
                (2, _) => {}
                (3, false) => positive(&key("omega_b_rad_s"), hp.omega_b, " rad/s")?,
                (o, true) => {
                    return Err(err(
                        key("order"),
                        format!("must be 2 for a rotational high-pass, got {o}"),
                    ));
                }
                (o, false) => {
                    return Err(err(key("order"), format!("must be 2 or 3, got {o}")));
                }
            }
        }
        let t = &self.tilt;
        within("tilt.scale", t.scale, f64::MIN, f64::MAX, "")?;
        positive("tilt.omega_rad_s", t.omega, " rad/s")?;
        positive("tilt.zeta", t.zeta, "")?;
        let rp_velocity = self.dof[3].velocity.min(self.dof[4].velocity);
        up_to(
            "tilt.rate_limit_deg_s",
            t.rate_limit_rad_s.to_degrees(),
            rp_velocity.to_degrees(),
            "°/s",
        )
        .map_err(|e| {
            err(
                e.key,
                format!(
                    "{} (at most the roll and pitch velocity limits, limits.roll.velocity_deg_s and limits.pitch.velocity_deg_s)",
                    e.message
                ),
            )
        })?;
        let tilt_room = self.dof[3]
            .max
            .min(-self.dof[3].min)
            .min(self.dof[4].max)
            .min(-self.dof[4].min)
            .min(1.2);
        up_to(
            "tilt.max_deg",
            t.max_rad.to_degrees(),
            tilt_room.to_degrees(),
            "°",
        )
        .map_err(|e| {
            err(
                e.key,
                format!(
                    "{} (within the roll and pitch limits, at most 68.75°)",
                    e.message
                ),
            )
        })?;
        Ok(())
    }

    /// What follows from the keys together.
    fn derived(&self, dt_s: f64) -> Result<(), PlatformError> {
        for (i, l) in self.dof.iter().enumerate() {
            // The jerk must be able to build the acceleration before the
            // velocity crosses half the range: otherwise the limits
            // contradict each other.
            if l.acceleration / l.jerk > 0.5 * (l.max - l.min) / l.velocity {
                return Err(err(
                    Field::Jerk.key(i),
                    format!(
                        "{} is too small to reach the acceleration limit {} before crossing half the range at the velocity limit {}",
                        Field::Jerk.show(i, l.jerk),
                        Field::Acceleration.show(i, l.acceleration),
                        Field::Velocity.show(i, l.velocity)
                    ),
                ));
            }
        }
        let g = &self.geometry;
        let a = &self.actuators;
        // The neutral and park poses lie inside the band (the usable stroke
        // less the descents' room): the engage ends at neutral through the
        // gate's checks, and the way down to park needs the room.
        let check_reachable = |pose: &Pose, key: &str, what: &str| -> Result<(), PlatformError> {
            let l = g.lengths(pose);
            let (lo, hi) = a.usable_stroke(self.stroke_margin_m);
            let (band_lo, band_hi) = a.band(self.stroke_margin_m);
            for (i, li) in l.iter().enumerate() {
                if !(*li >= lo && *li <= hi) {
                    return Err(err(
                        key,
                        format!(
                            "{what} is unreachable: actuator {} would be {li:.5} m, outside the usable stroke [{lo:.5}, {hi:.5}] m ({GEOMETRY_KEYS} and {STROKE_KEYS} do not meet)",
                            i + 1
                        ),
                    ));
                }
                if !(*li >= band_lo && *li <= band_hi) {
                    return Err(err(
                        key,
                        format!(
                            "{what} is too close to an end of the usable stroke: actuator {} would be {li:.5} m, outside [{band_lo:.5}, {band_hi:.5}] m (the usable stroke less the {:.5} m the way down to park keeps at each end)",
                            i + 1,
                            a.descent_room(self.stroke_margin_m)
                        ),
                    ));
                }
            }
            Ok(())
        };
        check_reachable(&[0.0; 6], "geometry.neutral_height_m", "the neutral pose")?;
        let sigma = g.smallest_singular_value(&[0.0; 6]);
        if sigma.is_nan() || sigma <= 1e-3 {
            return Err(err(
                "geometry",
                format!(
                    "singular geometry: the actuator Jacobian at neutral has smallest singular value {sigma:.3e} (< 1e-3), the platform cannot hold every direction ({GEOMETRY_KEYS})"
                ),
            ));
        }
        check_reachable(&self.park_pose(), "safety.park_heave_m", "the park pose")?;
        let [iv, ia, ij] = self.implied_actuator_rates();
        for (key, have, need, unit, what) in [
            ("actuators.velocity_m_s", a.velocity, iv, "m/s", "velocity"),
            (
                "actuators.acceleration_m_s2",
                a.acceleration,
                ia,
                "m/s²",
                "acceleration",
            ),
            ("actuators.jerk_m_s3", a.jerk, ij, "m/s³", "jerk"),
        ] {
            if have < need {
                return Err(err(
                    key,
                    format!(
                        "inconsistent limits: {} {unit} is below the {need:.3} {unit} the per-DOF limits can ask of one actuator inside the workspace (the limits, {GEOMETRY_KEYS} and {STROKE_KEYS}); lower the DOF {what} limits or raise the actuator's",
                        show(have)
                    ),
                ));
            }
        }
        for i in 0..6 {
            let (hp, key) = if i < 3 {
                (&self.translation_hp[i], format!("washout.{}", DOF_NAMES[i]))
            } else {
                (
                    &self.rotation_hp[i - 3],
                    format!("washout.{}", DOF_NAMES[i]),
                )
            };
            self.high_pass(hp, i >= 3, dt_s, &key)?;
        }
        if Lti::low_pass_2(self.tilt.omega, self.tilt.zeta, dt_s).is_none() {
            return Err(err(
                "tilt.omega_rad_s",
                format!(
                    "the tilt low-pass ({} rad/s, zeta {}) cannot be discretised at this tick",
                    show(self.tilt.omega),
                    show(self.tilt.zeta)
                ),
            ));
        }
        Ok(())
    }

    /// The gate's limits: the profile's, with heave's lower limit raised to
    /// the park height where it lies below it (the park pose is the lowest
    /// the platform goes, so the way down to park never rises).
    pub fn gate_limits(&self) -> [super::gate::AxisLimits; 6] {
        let mut l = self.dof;
        l[2].min = l[2].min.max(self.park_heave_m);
        l
    }

    /// The gate at rest at park, the stop bounds, the plans' shares and the
    /// time bounds; refused when a stop cannot be bounded or
    /// `park_time_s` is too short.
    fn bounds(&self, dt_s: f64) -> Result<(PlatformBounds, Gate), PlatformError> {
        let park = self.park_pose();
        let dof = self.gate_limits();
        let gate = Gate::new(
            dof,
            self.actuators,
            self.geometry.clone(),
            self.stroke_margin_m,
            self.gate_bandwidth_rad_s,
            dt_s,
            &park,
            &park,
        );
        let axes = *gate.stop_bounds();
        for (i, b) in axes.iter().enumerate() {
            if !b.finite {
                return Err(err(
                    Field::Jerk.key(i),
                    format!(
                        "the brake from full speed ({} = {}) and full acceleration ({} = {}) does not stop within {LONGEST_STOP_S} s at jerk {} and this tick ({} s)",
                        Field::Velocity.key(i),
                        Field::Velocity.show(i, dof[i].velocity),
                        Field::Acceleration.key(i),
                        Field::Acceleration.show(i, dof[i].acceleration),
                        Field::Jerk.show(i, dof[i].jerk),
                        show(dt_s)
                    ),
                ));
            }
        }
        let w = gate.top_radius_m();
        let fit = |share: Share| {
            plan::fit_share(&dof, &self.actuators, share, w).ok_or_else(|| {
                err(
                    "actuators.velocity_m_s",
                    "the actuators are too slow for any planned move within the DOF limits (at a thousandth of them)",
                )
            })
        };
        let (gentle, fast) = (fit(GENTLE)?, fit(FAST)?);
        // The farthest corner of the DOF box from park, per axis.
        let far: Pose = std::array::from_fn(|i| {
            (dof[i].max - park[i])
                .abs()
                .max((dof[i].min - park[i]).abs())
        });
        let ramp = (self.ramp_s / dt_s).ceil() as u64;
        let too_long = |what: &str| {
            err(
                "safety.park_time_s",
                format!(
                    "the {what} would take more than 10⁹ ticks at these limits (the slowest: {})",
                    self.slowest_axis(&far, gentle)
                ),
            )
        };
        let descent = |share: Share, min_ticks: u64, what: &str| {
            plan::line_profile(&far, &dof, share, dt_s, min_ticks)
                .map(|p| p.ticks())
                .ok_or_else(|| too_long(what))
        };
        let fast_descent = descent(fast, 0, "e-stop's descent")?;
        let gentle_descent = descent(gentle, ramp, "park's descent")?;
        let rise: Pose = std::array::from_fn(|i| -park[i]);
        let engage = plan::line_profile(&rise, &dof, gentle, dt_s, ramp)
            .ok_or_else(|| too_long("engage"))?;
        let brake_ticks = axes.iter().map(|b| b.brake + b.settle).max().unwrap_or(0) + 1;
        let soft_ticks = axes.iter().map(|b| b.soft).max().unwrap_or(0);
        let park_ticks = soft_ticks + 1 + brake_ticks + gentle_descent + 2;
        let estop_ticks = (brake_ticks + fast_descent).max(gentle_descent) + 2;
        let b = PlatformBounds {
            dt_s,
            gentle,
            fast,
            axes,
            ramp_ticks: ramp,
            engage,
            brake_ticks,
            soft_ticks,
            fast_descent_ticks: fast_descent,
            gentle_descent_ticks: gentle_descent,
            park_ticks,
            estop_ticks,
        };
        // In ticks: parked by tick ⌊park_time_s / dt⌋ (a decimal park time
        // that is a whole number of ticks counts as one).
        let allowed = (self.park_time_s / dt_s * (1.0 + 1e-12)).floor() as u64;
        if park_ticks.max(estop_ticks) > allowed {
            // Rounded up to the millisecond: a park time of that is enough.
            let s = |t: u64| show((t as f64 * dt_s * 1e3 * (1.0 - 1e-12)).ceil() / 1e3);
            return Err(err(
                "safety.park_time_s",
                format!(
                    "{} s is shorter than the {} s this profile needs from the worst state: park = soft stop {} s + brake to rest {} s + descent {} s (at least safety.ramp_s = {} s; the slowest axis: {}); e-stop = brake {} s + descent {} s",
                    show(self.park_time_s),
                    s(park_ticks.max(estop_ticks)),
                    s(soft_ticks),
                    s(brake_ticks),
                    s(gentle_descent),
                    show(self.ramp_s),
                    self.slowest_axis(&far, gentle),
                    s(brake_ticks),
                    s(fast_descent)
                ),
            ));
        }
        Ok((b, gate))
    }

    /// The axis whose velocity limit sets the pace of a move by `d`, as
    /// `key = value` in the file's units.
    fn slowest_axis(&self, d: &Pose, share: Share) -> String {
        let dof = self.gate_limits();
        let mut worst = (f64::INFINITY, 0);
        for i in 0..6 {
            if d[i] > 0.0 {
                let rate = share.v * dof[i].velocity / d[i];
                if rate < worst.0 {
                    worst = (rate, i);
                }
            }
        }
        let i = worst.1;
        format!(
            "{} = {} over {}",
            Field::Velocity.key(i),
            Field::Velocity.show(i, dof[i].velocity),
            Field::Max.show(i, d[i])
        )
    }

    /// The most one actuator's velocity, acceleration and jerk can reach
    /// when every DOF moves within its limits, over reachable poses of the
    /// DOF box (its 64 corners and 400 fixed pseudo-random poses): from the
    /// Jacobian J and the Hessians H of the lengths,
    /// `Σ|J|V`, `Σ|J|A + Σ|H|VV`, `Σ|J|Jk + 3Σ|H|VA`, plus 10 % for
    /// third-order terms and sampling.
    pub fn implied_actuator_rates(&self) -> [f64; 3] {
        let g = &self.geometry;
        let a = &self.actuators;
        let reachable = |q: &Pose| {
            g.lengths(q)
                .iter()
                .all(|l| *l >= a.min_length_m && *l <= a.max_length_m)
        };
        let mut poses: Vec<Pose> = Vec::new();
        for corner in 0..64u32 {
            poses.push(std::array::from_fn(|j| {
                if corner & (1 << j) != 0 {
                    self.dof[j].max
                } else {
                    self.dof[j].min
                }
            }));
        }
        let mut seed = 0x2545_F491_4F6C_DD1D_u64;
        for _ in 0..400 {
            poses.push(std::array::from_fn(|j| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                self.dof[j].min + u * (self.dof[j].max - self.dof[j].min)
            }));
        }
        poses.push([0.0; 6]);
        let (v, acc, jk) = (
            self.dof.map(|d| d.velocity),
            self.dof.map(|d| d.acceleration),
            self.dof.map(|d| d.jerk),
        );
        let h = 1e-4;
        let mut worst = [0.0f64; 3];
        for q in poses.iter().filter(|q| reachable(q)) {
            let jac = g.jacobian(q);
            for i in 0..6 {
                let mut r = [0.0; 3];
                for j in 0..6 {
                    r[0] += jac[i][j].abs() * v[j];
                    r[1] += jac[i][j].abs() * acc[j];
                    r[2] += jac[i][j].abs() * jk[j];
                }
                for j in 0..6 {
                    for k in j..6 {
                        let at = |sj: f64, sk: f64| {
                            let mut p = *q;
                            p[j] += sj * h;
                            p[k] += sk * h;
                            g.lengths(&p)[i]
                        };
                        let hjk = ((at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0))
                            / (4.0 * h * h))
                            .abs();
                        let m = if j == k { 1.0 } else { 2.0 };
                        r[1] += m * hjk * v[j] * v[k];
                        r[2] +=
                            3.0 * hjk * (v[j] * acc[k] + if j == k { 0.0 } else { v[k] * acc[j] });
                    }
                }
                for (w, x) in worst.iter_mut().zip(r) {
                    *w = w.max(1.1 * x);
                }
            }
        }
        worst
    }

    /// The park pose: neutral lowered by `park_heave_m`.
    pub fn park_pose(&self) -> Pose {
        [0.0, 0.0, self.park_heave_m, 0.0, 0.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_show_in_their_shortest_round_form() {
        assert_eq!(show(21.0f64.to_radians().to_degrees()), "21");
        assert_eq!(show(0.0905), "0.0905");
        assert_eq!(show(1e300), "1e300");
        assert_eq!(show(-0.175), "-0.175");
        assert_eq!(show(f64::NAN), "NaN");
    }
}
