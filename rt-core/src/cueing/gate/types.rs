//! The gate's plain types: limits, states, targets, what one tick is asked
//! and reports, the brake's span and the descent certificate.

use crate::cueing::geometry::Pose;

/// Limits of one degree of freedom (m or rad, per s, s², s³).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisLimits {
    /// Lowest position relative to neutral.
    pub min: f64,
    /// Highest position relative to neutral.
    pub max: f64,
    /// |velocity| limit.
    pub velocity: f64,
    /// |acceleration| limit.
    pub acceleration: f64,
    /// |jerk| limit.
    pub jerk: f64,
}

/// Actuator limits, the same for all six.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorLimits {
    /// Shortest length, joint centre to joint centre, m.
    pub min_length_m: f64,
    /// Longest length, m.
    pub max_length_m: f64,
    /// |velocity| limit, m/s.
    pub velocity: f64,
    /// |acceleration| limit, m/s².
    pub acceleration: f64,
    /// |jerk| limit, m/s³.
    pub jerk: f64,
}

impl ActuatorLimits {
    /// The usable stroke: the lengths less the end-stop cushion
    /// (`stroke_margin_m`) at both ends, m. No setpoint of any state leaves
    /// it: it is a limit like the others.
    pub fn usable_stroke(&self, stroke_margin_m: f64) -> (f64, f64) {
        (
            self.min_length_m + stroke_margin_m,
            self.max_length_m - stroke_margin_m,
        )
    }

    /// The room the descents keep at each end of the usable stroke, m: 1 %
    /// of its half, at most 1 mm (assumed: far below what a rider feels of
    /// the workspace, and room for the descent certificate's chord bound
    /// within its 48 evaluations). The straight line down to park can dip
    /// below both of its ends (a leg's length along a line of poses is
    /// convex in the translation), and the chord bound that certifies it
    /// may use the room, never more.
    pub fn descent_room(&self, stroke_margin_m: f64) -> f64 {
        let (lo, hi) = self.usable_stroke(stroke_margin_m);
        (0.005 * (hi - lo)).min(1e-3)
    }

    /// The band: the usable stroke less [`ActuatorLimits::descent_room`]
    /// at each end, m. The brakes' boxes of every accepted state are
    /// certified inside it, and the neutral and park poses lie in it.
    pub fn band(&self, stroke_margin_m: f64) -> (f64, f64) {
        let (lo, hi) = self.usable_stroke(stroke_margin_m);
        let r = self.descent_room(stroke_margin_m);
        (lo + r, hi - r)
    }
}

/// State of one axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisState {
    /// Position relative to neutral.
    pub p: f64,
    /// Velocity.
    pub v: f64,
    /// Acceleration.
    pub a: f64,
}

/// What the cueing stage asks of one axis: position, velocity,
/// acceleration and jerk (feed-forward).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Target {
    /// Position.
    pub p: f64,
    /// Velocity.
    pub v: f64,
    /// Acceleration.
    pub a: f64,
    /// Jerk.
    pub j: f64,
}

/// A stop is complete, and the residue is zeroed, below this |velocity|
/// (m/s or rad/s: far below what an actuator resolves)…
pub const REST_V: f64 = 1e-7;
/// …and this |acceleration| (a step of 1e-5 in one tick is a jerk of at
/// most 1 m/s³ or rad/s³ even at the fastest tick, 10 µs, and 0.01 at
/// 1 kHz: far below any jerk limit).
pub const REST_A: f64 = 1e-5;

/// The positions one axis passes through from a state until the brake has
/// stopped it, and where it stops.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Span {
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// Where the brake counts as stopped.
    pub(super) stop: f64,
    /// Its motion after that is within ± r of `stop`.
    pub(super) r: f64,
}

impl Span {
    pub(super) fn at(p: f64) -> Self {
        Self {
            lo: p,
            hi: p,
            stop: p,
            r: 0.0,
        }
    }
}

/// What the gate is asked to do in one tick.
#[derive(Clone, Copy, Debug)]
pub enum Drive<'a> {
    /// Follow these targets as closely as the limits and checks allow.
    Track(&'a [Target; 6]),
    /// The soft stop of a park, as closely as the checks allow.
    SoftStop,
    /// The brake (the present state is accepted: it is certified).
    Brake,
    /// Move to these states (a planned move from accepted states, engage),
    /// checked like any candidate; if they fail, brake instead.
    Plan(&'a [AxisState; 6]),
    /// Move to these states unchecked: a descent along a certified line,
    /// from which nothing will brake.
    Descend(&'a [AxisState; 6]),
}

/// What limited the gate in one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GateReport {
    /// Bit i: degree of freedom i did not get the tracking jerk (a limit
    /// cut it, or the braking check scaled it back).
    pub limited_dofs: u32,
    /// Bit i: the braking check (not just a jerk or acceleration clamp)
    /// scaled degree of freedom i back.
    pub braked_dofs: u32,
    /// The combined-pose (stroke), actuator-rate or descent check scaled
    /// the step back.
    pub actuator_limited: bool,
    /// A step whose safety rests on the load-time check that the DOF limits
    /// cannot ask an actuator for more than its own limits (the brake, a
    /// descent) broke an actuator rate limit between that check's samples
    /// (never seen; counted by the caller and flagged in the frame).
    pub unproven: bool,
    /// A planned state ([`Drive::Plan`]) was not accepted; the gate braked.
    pub plan_refused: bool,
}

/// A certified straight line from a stop pose down to park.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct DescentCert {
    /// The stop pose the line starts from.
    pub(super) from: Pose,
    /// The least distance of any length on it from the allowed stroke, m.
    pub(super) margin: f64,
}

/// Fixtures shared by the tests of the gate's parts.
#[cfg(test)]
pub(super) mod fixtures {
    use super::AxisLimits;

    /// The heave limits of the axis tests.
    pub(crate) fn heave() -> AxisLimits {
        AxisLimits {
            min: -0.18,
            max: 0.18,
            velocity: 0.3,
            acceleration: 4.9,
            jerk: 250.0,
        }
    }
}
