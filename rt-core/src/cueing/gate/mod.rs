//! The safety gate: the last stage before a setpoint leaves the loop. No
//! input and no command reaches the output except through it.
//!
//! Each degree of freedom is a triple integrator driven by a jerk that is
//! constant over a tick and integrated exactly, so position, velocity,
//! acceleration and jerk of the output are one consistent trajectory.
//! Safety is an invariant, not a clamp. A state is *accepted* only when
//!
//! 1. the fixed braking policy started from it stays inside every position
//!    and velocity limit and stops within the axis's brake bound
//!    ([`StopBounds::brake`], measured at construction from the worst states
//!    the limits allow), per axis;
//! 2. all six strokes stay inside the *band* (the usable stroke less the
//!    descents' room at each end, [`Gate::band`]) over the whole box of
//!    poses the brakes pass through (Jacobian at the box centre plus a
//!    curvature bound), and the actuator rates of the step are within their
//!    limits;
//! 3. the straight line from where the brakes stop to the park pose keeps
//!    all six strokes inside the usable stroke (the *descent certificate*,
//!    below), for which the band leaves room.
//!
//! No length of any state therefore leaves the usable stroke: the end-stop
//! cushion (`stroke_margin_m`) is never entered, by the brakes nor by the
//! descents (issue 29: the descents used to be certified a millimetre into
//! the cushion).
//!
//! Every tick the gate tries the wanted jerk (tracking, or the soft stop of
//! a park) and, failing that, blends of it with the braking jerk; it accepts
//! the first candidate whose next state is accepted. The braking jerk
//! always leads from an accepted state to an accepted one (the brake's
//! trajectory from the next state is the tail of the one already checked,
//! and it stops at the same pose), so by induction every state the gate is
//! in can be braked to rest within the bound and then moved down to park
//! along a certified line: this is what lets park and e-stop promise their
//! time bound from any state ([`super::Cueing`]). Acceleration is bounded by
//! construction of the jerk interval, jerk by its clamp.
//!
//! A failing candidate first holds the axes that push an actuator at its
//! end, then is scaled back towards the brake; the brake is the last resort.
//!
//! Descent certificate: the lengths `l(s)` along `q(s) = S + s·(P − S)` from
//! the brakes' stop pose `S` to park `P` are bounded on an interval
//! `[a, b]` of `s` by the chord, `max(l(a), l(b)) + M(b − a)²/8`, with
//! `M ≤ A1²/l_min + w·(Σ|Δθ|)²` for the interval's displacement (the leg
//! vector's first and second derivatives, `plan` module doc); the interval
//! is bisected until every piece is inside or a budget of 48 length
//! evaluations is spent (then the candidate is refused). The brakes' residual
//! motion after "stopped" (a box of half-widths `r`) and a later stop pose
//! `S'` are covered by the Lipschitz bound `|Δl| ≤ |Δx| + w·Σ|Δθ|`: a
//! certificate from `S` with margin `m` covers every `S'` with
//! `lip(S' − S) + lip(r) ≤ m`, so it is recomputed only when the stop pose
//! has moved that far.

mod actuators;
mod axis;
mod bounds;
mod descent;
mod residue;
mod step;
mod stop_law;
mod types;

pub use bounds::{LONGEST_STOP_S, StopBounds};
pub use types::{ActuatorLimits, AxisLimits, AxisState, Drive, GateReport, REST_A, REST_V, Target};

use super::geometry::{Geometry, Pose};
use axis::Axis;
use types::{DescentCert, Span};

/// The six-axis gate.
#[derive(Clone, Debug)]
pub struct Gate {
    axes: [Axis; 6],
    bounds: [StopBounds; 6],
    state: [AxisState; 6],
    geometry: Geometry,
    act: ActuatorLimits,
    stroke_margin_m: f64,
    /// Largest distance of a top joint from the platform origin, m.
    top_radius_m: f64,
    /// Lengths at the last three ticks, newest first.
    history: [[f64; 6]; 3],
    /// Per actuator, the stroke range certified for the present state's
    /// braking trajectory.
    cert: [(f64, f64); 6],
    /// Per axis, the positions the brake passes through from the present
    /// state (checked when the state was accepted).
    span: [Span; 6],
    /// The line down to park from where the present state's brake stops.
    descent: DescentCert,
    park: Pose,
    park_lengths: [f64; 6],
    dt: f64,
}

impl Gate {
    /// A gate at rest at `pose`, whose descents go to `park`. Measures the
    /// stop bounds of every axis (at most [`LONGEST_STOP_S`] each).
    #[allow(clippy::too_many_arguments)] // construction only
    pub fn new(
        limits: [AxisLimits; 6],
        actuators: ActuatorLimits,
        geometry: Geometry,
        stroke_margin_m: f64,
        bandwidth_rad_s: f64,
        dt: f64,
        pose: &Pose,
        park: &Pose,
    ) -> Self {
        let top_radius_m = geometry
            .top_m
            .iter()
            .map(|t| (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt())
            .fold(0.0, f64::max);
        let mut axes = limits.map(|l| Axis::new(l, dt, bandwidth_rad_s));
        let bounds = axes.map(|a| a.bounds());
        for (a, b) in axes.iter_mut().zip(&bounds) {
            if b.finite {
                a.brake_max = b.brake as usize;
            }
        }
        let park_lengths = geometry.lengths(park);
        let mut g = Self {
            axes,
            bounds,
            state: [AxisState::default(); 6],
            geometry,
            act: actuators,
            stroke_margin_m,
            top_radius_m,
            history: [[0.0; 6]; 3],
            cert: [(0.0, 0.0); 6],
            span: [Span::default(); 6],
            descent: DescentCert {
                from: *park,
                margin: 0.0,
            },
            park: *park,
            park_lengths,
            dt,
        };
        g.rest_at(pose);
        g
    }

    /// Puts the gate at rest at `pose` (construction, the end of a descent
    /// and tests: a running gate never jumps). Its descent certificate is
    /// computed afresh (a pose from which no certified line leads to park
    /// gets margin −1: every step from it is refused but the brake).
    pub fn rest_at(&mut self, pose: &Pose) {
        for (s, p) in self.state.iter_mut().zip(pose) {
            *s = AxisState {
                p: *p,
                v: 0.0,
                a: 0.0,
            };
        }
        let l = self.geometry.lengths(pose);
        self.history = [l; 3];
        self.cert = l.map(|x| (x, x));
        self.span = pose.map(Span::at);
        self.descent = DescentCert {
            from: *pose,
            margin: self.certify_descent(pose, 0.0).unwrap_or(-1.0),
        };
    }

    /// Zeroes the residue of a completed stop (|v| ≤ [`REST_V`],
    /// |a| ≤ [`REST_A`] on every axis): the platform is at rest where it is.
    /// Returns false, changing nothing, if it is not that close to rest.
    pub fn settle(&mut self) -> bool {
        if !self.at_rest() {
            return false;
        }
        for (s, sp) in self.state.iter_mut().zip(self.span.iter_mut()) {
            s.v = 0.0;
            s.a = 0.0;
            *sp = Span::at(s.p);
        }
        true
    }

    /// Whether every axis is within [`REST_V`] and [`REST_A`] of rest.
    pub fn at_rest(&self) -> bool {
        self.state
            .iter()
            .all(|s| s.v.abs() <= REST_V && s.a.abs() <= REST_A)
    }

    /// Whether every axis counts as stopped (the end of a soft stop).
    pub fn stopped(&self) -> bool {
        self.axes.iter().zip(&self.state).all(|(a, s)| a.stopped(s))
    }

    /// Current axis states.
    pub fn state(&self) -> &[AxisState; 6] {
        &self.state
    }

    /// Current pose.
    pub fn pose(&self) -> Pose {
        self.state.map(|s| s.p)
    }

    /// Current actuator lengths.
    pub fn lengths(&self) -> [f64; 6] {
        self.history[0]
    }

    /// Per axis, the positions the brake passes through from the present
    /// state until it has stopped (certified when the state was accepted;
    /// kept, as a superset, while braking).
    pub fn braking_span(&self) -> [(f64, f64); 6] {
        self.span.map(|s| (s.lo, s.hi))
    }

    /// The measured stop bounds per axis.
    pub fn stop_bounds(&self) -> &[StopBounds; 6] {
        &self.bounds
    }

    /// The usable stroke, m ([`ActuatorLimits::usable_stroke`]).
    pub fn usable_stroke(&self) -> (f64, f64) {
        self.act.usable_stroke(self.stroke_margin_m)
    }

    /// The stroke the brakes' boxes are certified inside, m
    /// ([`ActuatorLimits::band`]).
    pub fn band(&self) -> (f64, f64) {
        self.act.band(self.stroke_margin_m)
    }

    /// The geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// Largest distance of a top joint from the platform origin, m.
    pub fn top_radius_m(&self) -> f64 {
        self.top_radius_m
    }
}
