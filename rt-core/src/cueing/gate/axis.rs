//! One axis of the gate: its gains and "stopped" thresholds, the exact
//! per-tick integration, the jerk clamps, the brake's and the soft stop's
//! jerks, tracking, and the braking check of a candidate state
//! ([`Axis::safe`]).

use super::residue::Residue;
use super::stop_law::{CURVE_JERK, SOFT_ACCELERATION, SOFT_JERK, stop_law};
use super::types::{AxisLimits, AxisState, Span, Target};

/// Braking counts as stopped below this |velocity| (m/s or rad/s)…
const STOP_V: f64 = 1e-4;
/// …and this |acceleration|; the motion left after that is < 1e-5.
const STOP_A: f64 = 1e-2;
/// Position margin inside the limits for the braking check (the motion
/// left after "stopped" is bounded and checked explicitly as well).
const MARGIN_P: f64 = 1e-5;

#[derive(Clone, Copy, Debug)]
pub(super) struct Axis {
    pub(super) lim: AxisLimits,
    pub(super) dt: f64,
    /// `1/dt`: the jerk clamps run in every step of every braking check,
    /// where a division's latency is on the dependency chain.
    inv_dt: f64,
    // Brake: the stop law with gains kb_a (acceleration loop) and kb_v
    // (velocity), poles kb_a and kb_v near rest.
    kb_a: f64,
    kb_v: f64,
    // Soft stop: the same law with gains of at most 75 and 37.5 1/s (a
    // quarter of the brake's at 1 kHz), within softer limits.
    ks_a: f64,
    ks_v: f64,
    // Tracking cascade gains.
    kp: f64,
    kv: f64,
    ka: f64,
    pub(super) v_check: f64,
    /// "Stopped" thresholds of this axis: small enough that the brake is
    /// linear (unclamped) from there on.
    pub(super) stop_v: f64,
    pub(super) stop_a: f64,
    /// The brake from an accepted state stops within this many ticks.
    pub(super) brake_max: usize,
    /// The brake's linear region as a discrete system ([`Residue`]).
    residue: Residue,
}

impl Axis {
    pub(super) fn new(lim: AxisLimits, dt: f64, bandwidth: f64) -> Self {
        let kb_a = (300.0f64).min(0.3 / dt);
        let ka = (16.0 * bandwidth).min(0.5 / dt);
        let bandwidth = bandwidth.min(ka / 16.0);
        let kb_v = kb_a / 2.0;
        // Below these the brake is in its linear region (k|v| below the
        // curve and the acceleration limit), its demand
        // kb_a·kb_v·|v| + 1.5·kb_a·|a| at most an eighth of the jerk limit,
        // and the acceleration far from its limit: the brake is a linear
        // system from there to rest.
        let stop_a = STOP_A
            .min(0.05 * lim.jerk / kb_a)
            .min(0.1 * lim.acceleration);
        let stop_v = STOP_V
            .min(stop_a / kb_v)
            .min(CURVE_JERK * lim.jerk / (kb_v * kb_v));
        let mut ax = Self {
            lim,
            dt,
            inv_dt: 1.0 / dt,
            kb_a,
            kb_v,
            ks_a: kb_a.min(75.0),
            ks_v: 0.5 * kb_a.min(75.0),
            kp: bandwidth,
            kv: 4.0 * bandwidth,
            ka,
            v_check: lim.velocity * 0.999,
            stop_v,
            stop_a,
            brake_max: 0,
            residue: Residue::new(kb_a * kb_v, kb_a + kb_v, dt),
        };
        ax.brake_max = ax.longest() as usize;
        ax
    }

    #[inline]
    pub(super) fn integrate(&self, s: AxisState, j: f64) -> AxisState {
        let dt = self.dt;
        // Decays towards rest would reach subnormal numbers after ~20 s
        // (slow arithmetic on x86): flush what no actuator can resolve.
        let flush = |x: f64| if x.abs() < 1e-150 { 0.0 } else { x };
        AxisState {
            p: flush(s.p + dt * (s.v + dt * (0.5 * s.a + dt * j / 6.0))),
            v: flush(s.v + dt * (s.a + 0.5 * dt * j)),
            a: flush(s.a + dt * j),
        }
    }

    /// The jerk interval that keeps |a| ≤ `a_lim` at the end of the tick,
    /// |j| ≤ `j_lim`.
    #[inline]
    fn clamp_within(&self, s: AxisState, j: f64, a_lim: f64, j_lim: f64) -> f64 {
        let lo = (-j_lim).max((-a_lim - s.a) * self.inv_dt);
        let hi = j_lim.min((a_lim - s.a) * self.inv_dt);
        if lo > hi {
            // |a| beyond the bound: move towards it.
            return if s.a > 0.0 { -j_lim } else { j_lim };
        }
        j.clamp(lo, hi)
    }

    /// The jerk interval that keeps |a| ≤ A at the end of the tick.
    #[inline]
    fn clamp_jerk(&self, s: AxisState, j: f64) -> f64 {
        self.clamp_within(s, j, self.lim.acceleration, self.lim.jerk)
    }

    #[inline]
    pub(super) fn brake_jerk(&self, s: AxisState) -> f64 {
        let l = &self.lim;
        let want = stop_law(
            s.v,
            s.a,
            self.kb_a,
            self.kb_v,
            CURVE_JERK * l.jerk,
            l.acceleration,
        );
        self.clamp_jerk(s, want)
    }

    /// The soft stop of a park: the brake's law with gentler gains, within
    /// half the acceleration and a quarter of the jerk limit.
    #[inline]
    pub(super) fn soft_jerk(&self, s: AxisState) -> f64 {
        let (a_lim, j_lim) = (
            SOFT_ACCELERATION * self.lim.acceleration,
            SOFT_JERK * self.lim.jerk,
        );
        let want = stop_law(s.v, s.a, self.ks_a, self.ks_v, CURVE_JERK * j_lim, a_lim);
        let j = self.clamp_within(s, want, a_lim, j_lim);
        self.clamp_jerk(s, j)
    }

    /// What the brake still moves after "stopped", from there: the least
    /// and greatest change of position to come ([`Residue`]).
    #[inline]
    fn residue(&self, s: &AxisState) -> (f64, f64) {
        self.residue.range(s.v, s.a, self.kb_v)
    }

    #[inline]
    pub(super) fn stopped(&self, s: &AxisState) -> bool {
        s.v.abs() <= self.stop_v && s.a.abs() <= self.stop_a
    }

    /// Tracking: a cascade position → velocity → acceleration → jerk with
    /// feed-forward of the target's velocity, acceleration and jerk. Each
    /// loop's correction is the smaller of a linear law (near the target)
    /// and the square-root law that can still be unwound within half the
    /// next level's limit (far from it), so large errors are closed near
    /// time-optimally without the overshoot a high-gain linear cascade
    /// shows against jerk saturation.
    /// The tracking jerk, and whether a limit (jerk, or the acceleration
    /// bound through it) cut it.
    #[inline]
    pub(super) fn track_jerk(&self, s: AxisState, t: &Target) -> (f64, bool) {
        let l = &self.lim;
        let fin = t.p.is_finite() && t.v.is_finite() && t.a.is_finite() && t.j.is_finite();
        let t = if fin { *t } else { Target::default() };
        let shaped = |e: f64, k: f64, next_limit: f64| {
            e.signum() * (k * e.abs()).min((next_limit * e.abs()).sqrt())
        };
        let pt = t.p.clamp(l.min + MARGIN_P, l.max - MARGIN_P);
        let vd = (t.v.clamp(-l.velocity, l.velocity) + shaped(pt - s.p, self.kp, l.acceleration))
            .clamp(-0.95 * l.velocity, 0.95 * l.velocity);
        let ad = (t.a.clamp(-l.acceleration, l.acceleration) + shaped(vd - s.v, self.kv, l.jerk))
            .clamp(-0.95 * l.acceleration, 0.95 * l.acceleration);
        let j = t.j.clamp(-l.jerk, l.jerk) + self.ka * (ad - s.a);
        let c = self.clamp_jerk(s, j);
        (c, c != j)
    }

    /// Where the brake from `s` goes until it stops, if it stays within the
    /// limits until then and stops within the axis's bound. The position
    /// bound is widened to the present position `now` (never beyond the true
    /// limits, by induction): a state resting inside the margin can always
    /// move back inwards instead of locking up.
    #[inline]
    pub(super) fn safe(&self, s: AxisState, now: f64) -> Option<Span> {
        let lo = (self.lim.min + MARGIN_P).min(now).max(self.lim.min);
        let hi = (self.lim.max - MARGIN_P).max(now).min(self.lim.max);
        let mut x = s;
        let (mut pmin, mut pmax) = (s.p, s.p);
        for _ in 0..=self.brake_max {
            if !(x.p >= lo && x.p <= hi && x.v.abs() <= self.v_check) {
                return None;
            }
            pmin = pmin.min(x.p);
            pmax = pmax.max(x.p);
            if self.stopped(&x) {
                let (down, up) = self.residue(&x);
                if x.p + down < lo || x.p + up > hi {
                    return None;
                }
                return Some(Span {
                    lo: pmin.min(x.p + down),
                    hi: pmax.max(x.p + up),
                    stop: x.p,
                    r: up.max(-down),
                });
            }
            x = self.integrate(x, self.brake_jerk(x));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::super::types::fixtures::heave;
    use super::*;

    #[test]
    fn brake_from_full_speed_stops_within_limits() {
        let ax = Axis::new(heave(), 1e-3, 10.0);
        let s = AxisState {
            p: 0.0,
            v: 0.25,
            a: 0.0,
        };
        let t = ax.safe(s, 0.0).expect("safe");
        assert!(t.lo >= -MARGIN_P && t.hi > 0.0 && t.hi < 0.02, "{t:?}");
        assert!(ax.safe(AxisState { p: 0.175, ..s }, 0.0).is_none());
    }

    #[test]
    fn a_step_target_is_reached_within_every_limit() {
        let ax = Axis::new(heave(), 1e-3, 10.0);
        let mut s = AxisState::default();
        let t = Target {
            p: 1.0, // beyond the limit: clamped
            ..Target::default()
        };
        let mut prev_a = 0.0;
        for _ in 0..5000 {
            let n = ax.integrate(s, ax.track_jerk(s, &t).0);
            s = if ax.safe(n, s.p).is_some() {
                n
            } else {
                ax.integrate(s, ax.brake_jerk(s))
            };
            assert!(s.p <= 0.18 && s.v.abs() <= 0.3 && s.a.abs() <= 4.9 + 1e-12);
            assert!(((s.a - prev_a) / 1e-3).abs() <= 250.0 + 1e-9);
            prev_a = s.a;
        }
        assert!((s.p - 0.18).abs() < 1e-3, "{s:?}");
    }
}
