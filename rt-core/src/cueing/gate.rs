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
//! 2. all six strokes stay inside the usable stroke over the whole box of
//!    poses the brakes pass through (Jacobian at the box centre plus a
//!    curvature bound), and the actuator rates of the step are within their
//!    limits;
//! 3. the straight line from where the brakes stop to the park pose keeps
//!    all six strokes inside the usable stroke (the *descent certificate*,
//!    below).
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

use super::geometry::{Geometry, Pose};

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

/// Braking counts as stopped below this |velocity| (m/s or rad/s)…
const STOP_V: f64 = 1e-4;
/// …and this |acceleration|; the motion left after that is < 1e-5.
const STOP_A: f64 = 1e-2;
/// A stop is complete, and the residue is zeroed, below this |velocity|
/// (m/s or rad/s: far below what an actuator resolves)…
pub const REST_V: f64 = 1e-7;
/// …and this |acceleration| (a step of 1e-5 in one tick is a jerk of at
/// most 1 m/s³ or rad/s³ even at the fastest tick, 10 µs, and 0.01 at
/// 1 kHz: far below any jerk limit).
pub const REST_A: f64 = 1e-5;
/// Rounding allowance when a candidate is compared with the stroke range
/// certified for the present state: lets a platform at rest against the
/// usable stroke's end move back. It cannot accumulate past
/// [`Gate::stroke_slack`] beyond the usable stroke.
const CERT_TOL: f64 = 1e-9;
/// Position margin inside the limits for the braking check (the motion
/// left after "stopped" is bounded and checked explicitly as well).
const MARGIN_P: f64 = 1e-5;
/// Length evaluations one descent certificate may spend.
const DESCENT_BUDGET: usize = 48;
/// The longest stop the bounds are measured for, s; a brake that has not
/// stopped by then makes the profile unusable.
pub const LONGEST_STOP_S: f64 = 120.0;
/// …and at most this many ticks of simulation per measured stop.
const LONGEST_STOP_TICKS: f64 = 2.0e6;

/// Share of the jerk limit the brake's switching curve plans with (the
/// rest is margin for its tracking).
const CURVE_JERK: f64 = 0.7;
/// Soft stop (park): at most this share of the acceleration limit…
const SOFT_ACCELERATION: f64 = 0.5;
/// …and of the jerk limit.
const SOFT_JERK: f64 = 0.25;

/// The stop law of the brake and the soft stop: the wanted acceleration is
/// `−sign(v)·min(k|v|, √(2·jc·|v|), a_lim)` — linear near rest, the
/// jerk-limited switching curve (on which velocity and acceleration reach
/// zero together at jerk `jc`) further out, the acceleration limit beyond —
/// tracked with gain `ka`, its own rate of change fed forward. Near rest it
/// is the linear system `j = −ka·k·v − (ka + k)·a` with real poles `ka` and
/// `k`: no overshoot. (A plain linear law saturates against the jerk limit
/// far from rest and rings: on the bundled platform's rotations it took
/// 0.65 s and reversed the motion twice.)
#[inline]
fn stop_law(v: f64, a: f64, ka: f64, k: f64, jc: f64, a_lim: f64) -> f64 {
    let av = v.abs();
    let lin = k * av;
    // lin ≤ √(2·jc·|v|) ⇔ k²·|v| ≤ 2·jc: the root only off the linear region
    // (this runs in every step of every braking check).
    let (mag, slope) = if k * lin <= 2.0 * jc && lin <= a_lim {
        (lin, k)
    } else {
        let sq = (2.0 * jc * av).sqrt();
        if lin <= sq.min(a_lim) {
            (lin, k)
        } else if sq <= a_lim {
            (sq, jc / sq)
        } else {
            (a_lim, 0.0)
        }
    };
    ka * (-mag.copysign(v) - a) - slope * a
}

/// How long one axis's stops can take from any accepted state, in ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StopBounds {
    /// The brake reaches "stopped" (|v| ≤ 1e-4, |a| ≤ 1e-2 or less) within
    /// this (enforced: a state whose brake takes longer is not accepted).
    pub brake: u64,
    /// From "stopped" to rest ([`REST_V`], [`REST_A`]) under the brake.
    pub settle: u64,
    /// The soft stop of a park reaches "stopped" within this from the
    /// worst states (measured; the park switches to the brake after it).
    pub soft: u64,
    /// Whether every measured stop ended within [`LONGEST_STOP_S`].
    pub finite: bool,
}

#[derive(Clone, Copy, Debug)]
struct Axis {
    lim: AxisLimits,
    dt: f64,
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
    v_check: f64,
    /// "Stopped" thresholds of this axis: small enough that the brake is
    /// linear (unclamped) from there on.
    stop_v: f64,
    stop_a: f64,
    /// The brake from an accepted state stops within this many ticks.
    brake_max: usize,
    /// The brake's linear region as a discrete system ([`Residue`]).
    residue: Residue,
}

/// The brake near rest is the linear system `x' = Φ·x`, `Δp = g·x` on
/// `x = (v, a)` (the stop law's linear region, exact per-tick integration).
/// `Φ` has two real eigenvalues `μ₁, μ₂` in (0, 1), so from a state the
/// position moves by `f(k) = Σ dᵢ·(1 − μᵢᵏ)` after k ticks, `dᵢ` the state's
/// eigen-components times `g·eᵢ/(1 − μᵢ)`. `f` extended to real k has at most
/// one extremum, so every position the brake still passes through lies
/// between `0`, `d₁ + d₂` and `f(t*)`: a tight, one-sided bound (a state at
/// rest against a limit moving away from it is not refused for a residue
/// that points the other way).
#[derive(Clone, Copy, Debug)]
struct Residue {
    /// `ln μᵢ`.
    ln_mu: [f64; 2],
    /// The inverse of the eigenvectors' matrix (state to eigen-components).
    inv: [[f64; 2]; 2],
    /// `g·eᵢ / (1 − μᵢ)`.
    w: [f64; 2],
    /// Whether the decomposition is usable (else a symmetric bound).
    ok: bool,
}

impl Residue {
    fn new(k1: f64, k2: f64, dt: f64) -> Self {
        let h2 = 0.5 * dt * dt;
        let h3 = dt * dt * dt / 6.0;
        let f = [[1.0 - h2 * k1, dt - h2 * k2], [-dt * k1, 1.0 - dt * k2]];
        let g = [dt - h3 * k1, h2 - h3 * k2];
        let tr = f[0][0] + f[1][1];
        let det = f[0][0] * f[1][1] - f[0][1] * f[1][0];
        let disc = 0.25 * tr * tr - det;
        let mut r = Self {
            ln_mu: [0.0; 2],
            inv: [[0.0; 2]; 2],
            w: [0.0; 2],
            ok: false,
        };
        if !(disc > 0.0 && f[0][1] != 0.0) {
            return r;
        }
        let mu = [0.5 * tr + disc.sqrt(), 0.5 * tr - disc.sqrt()];
        if !mu.iter().all(|m| *m > 0.0 && *m < 1.0) {
            return r;
        }
        // Columns (Φ₁₂, μ − Φ₁₁).
        let e = [[f[0][1], f[0][1]], [mu[0] - f[0][0], mu[1] - f[0][0]]];
        let d = e[0][0] * e[1][1] - e[0][1] * e[1][0];
        if d == 0.0 {
            return r;
        }
        r.inv = [[e[1][1] / d, -e[0][1] / d], [-e[1][0] / d, e[0][0] / d]];
        for i in 0..2 {
            r.w[i] = (g[0] * e[0][i] + g[1] * e[1][i]) / (1.0 - mu[i]);
        }
        r.ln_mu = [mu[0].ln(), mu[1].ln()];
        r.ok = true;
        r
    }

    /// The least and greatest position change still to come from `(v, a)`,
    /// widened by 1e-9 of the motion's scale for rounding.
    fn range(&self, v: f64, a: f64, p2: f64) -> (f64, f64) {
        let scale = 2.0 * a.abs() / (p2 * p2) + 3.0 * v.abs() / p2;
        if !self.ok {
            return (-scale, scale);
        }
        let al = [
            self.inv[0][0] * v + self.inv[0][1] * a,
            self.inv[1][0] * v + self.inv[1][1] * a,
        ];
        let d = [al[0] * self.w[0], al[1] * self.w[1]];
        let end = d[0] + d[1];
        let (mut lo, mut hi) = (end.min(0.0), end.max(0.0));
        let [l0, l1] = self.ln_mu;
        if d[0] != 0.0 && d[1] != 0.0 {
            let ratio = -(d[1] * l1) / (d[0] * l0);
            if ratio > 0.0 {
                let t = ratio.ln() / (l0 - l1);
                if t > 0.0 && t.is_finite() {
                    let ft = d[0] * (1.0 - (t * l0).exp()) + d[1] * (1.0 - (t * l1).exp());
                    lo = lo.min(ft);
                    hi = hi.max(ft);
                }
            }
        }
        let eps = 1e-9 * scale + 1e-15;
        (lo - eps, hi + eps)
    }
}

impl Axis {
    fn new(lim: AxisLimits, dt: f64, bandwidth: f64) -> Self {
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

    /// Ticks of the longest stop measured.
    fn longest(&self) -> u64 {
        (LONGEST_STOP_S / self.dt).min(LONGEST_STOP_TICKS) as u64
    }

    #[inline]
    fn integrate(&self, s: AxisState, j: f64) -> AxisState {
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
        let lo = (-j_lim).max((-a_lim - s.a) / self.dt);
        let hi = j_lim.min((a_lim - s.a) / self.dt);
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
    fn brake_jerk(&self, s: AxisState) -> f64 {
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
    fn soft_jerk(&self, s: AxisState) -> f64 {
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
    fn stopped(&self, s: &AxisState) -> bool {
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
    fn track_jerk(&self, s: AxisState, t: &Target) -> (f64, bool) {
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
    fn safe(&self, s: AxisState, now: f64) -> Option<Span> {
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

    /// Ticks a stop law takes from `s` to "stopped" (positions ignored);
    /// `Some(None)` if the velocity leaves its limit on the way (a state no
    /// check accepts), `None` beyond the longest stop measured.
    fn stop_ticks(&self, s: AxisState, soft: bool) -> Option<Option<u64>> {
        let mut x = s;
        for k in 0..=self.longest() {
            if x.v.abs() > self.v_check {
                return Some(None);
            }
            if self.stopped(&x) {
                return Some(Some(k));
            }
            let j = if soft {
                self.soft_jerk(x)
            } else {
                self.brake_jerk(x)
            };
            x = self.integrate(x, j);
        }
        None
    }

    /// The stop bounds of this axis: the brake and the soft stop from a grid
    /// of the states the limits allow (velocity up to its limit, acceleration
    /// up to its limit, both signs; those whose stop would pass the velocity
    /// limit are left out, as no check accepts them), and the brake's
    /// settling from the corners of the "stopped" box. The brake bound gets
    /// a quarter more than the worst grid state (it is enforced on every
    /// accepted state, so a state between the grid points that needs longer
    /// is only refused), the soft bound half more than its worst state of
    /// ordinary cueing (the park switches to the brake after it).
    fn bounds(&self) -> StopBounds {
        let n: i32 = 4;
        let (mut brake, mut soft, mut finite) = (0u64, 0u64, true);
        for iv in -n..=n {
            for ia in -n..=n {
                let s = AxisState {
                    p: 0.0,
                    v: self.v_check * iv as f64 / n as f64,
                    a: self.lim.acceleration * ia as f64 / n as f64,
                };
                match self.stop_ticks(s, false) {
                    Some(Some(k)) => brake = brake.max(k),
                    Some(None) => continue,
                    None => finite = false,
                }
                // The soft stop from the states of ordinary cueing, up to
                // half the velocity and half the acceleration limit (it is
                // for comfort: a state beyond them reaches its deadline
                // and the brake takes over).
                if iv.abs() % 2 == 0 && ia.abs() % 2 == 0 && iv.abs() <= n / 2 && ia.abs() <= n / 2
                {
                    match self.stop_ticks(s, true) {
                        Some(Some(k)) => soft = soft.max(k),
                        Some(None) => {}
                        None => finite = false,
                    }
                }
            }
        }
        // Settling: the brake is linear inside the "stopped" box, so a state
        // there is a convex combination of its corners and is at rest once
        // all four corners' trajectories are.
        let mut settle = 0u64;
        for (sv, sa) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let mut x = AxisState {
                p: 0.0,
                v: sv * self.stop_v,
                a: sa * self.stop_a,
            };
            let mut k = 0;
            while !(x.v.abs() <= REST_V && x.a.abs() <= REST_A) {
                if k > self.longest() {
                    finite = false;
                    break;
                }
                x = self.integrate(x, self.brake_jerk(x));
                k += 1;
            }
            settle = settle.max(k);
        }
        StopBounds {
            brake: brake + brake / 4 + 2,
            settle,
            soft: soft + soft / 2 + 10,
            finite,
        }
    }
}

/// The positions one axis passes through from a state until the brake has
/// stopped it, and where it stops.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Span {
    lo: f64,
    hi: f64,
    /// Where the brake counts as stopped.
    stop: f64,
    /// Its motion after that is within ± r of `stop`.
    r: f64,
}

impl Span {
    fn at(p: f64) -> Self {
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
struct DescentCert {
    /// The stop pose the line starts from.
    from: Pose,
    /// The least distance of any length on it from the allowed stroke, m.
    margin: f64,
}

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

    /// How far beyond the usable stroke (into the stroke margin) rounding
    /// in the certificate may ever reach: a quarter of the margin, at most
    /// 1 mm. Lengths therefore never pass the actuators' true ends.
    pub fn stroke_slack(&self) -> f64 {
        (0.25 * self.stroke_margin_m).min(1e-3)
    }

    /// The geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// Largest distance of a top joint from the platform origin, m.
    pub fn top_radius_m(&self) -> f64 {
        self.top_radius_m
    }

    /// The Lipschitz bound of the lengths for a pose change `d`:
    /// `|Δl| ≤ |Δx| + w·Σ|Δθ|` (module doc).
    #[inline]
    fn lip(&self, d: &Pose) -> f64 {
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            + self.top_radius_m * (d[3].abs() + d[4].abs() + d[5].abs())
    }

    /// The least distance of the lengths along the line from `stop` to park
    /// from the allowed stroke `[lo − slack, hi + slack]`, if it is at least
    /// `need` everywhere (module doc); `None` otherwise or when the budget
    /// runs out. No allocation.
    pub fn certify_descent(&self, stop: &Pose, need: f64) -> Option<f64> {
        let a = &self.act;
        let slack = self.stroke_slack();
        let (lo, hi) = (
            a.min_length_m + self.stroke_margin_m - slack,
            a.max_length_m - self.stroke_margin_m + slack,
        );
        let d: Pose = std::array::from_fn(|i| self.park[i] - stop[i]);
        let w = self.top_radius_m;
        let dx = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let rot = d[3].abs() + d[4].abs() + d[5].abs();
        let l_min = a.min_length_m;
        let margin_of = |la: &[f64; 6], lb: &[f64; 6], h: f64| {
            let arm = h * (dx + w * rot);
            let dev = (arm * arm / l_min + w * (h * rot) * (h * rot)) / 8.0;
            (0..6).fold(f64::INFINITY, |m, i| {
                m.min(hi - (la[i].max(lb[i]) + dev))
                    .min(la[i].min(lb[i]) - dev - lo)
            })
        };
        let mut stack = [(0.0f64, [0.0f64; 6], 0.0f64, [0.0f64; 6]); 24];
        stack[0] = (0.0, self.geometry.lengths(stop), 1.0, self.park_lengths);
        let mut top = 1;
        let mut evals = 1;
        let mut margin = f64::INFINITY;
        while top > 0 {
            top -= 1;
            let (sa, la, sb, lb) = stack[top];
            let m = margin_of(&la, &lb, sb - sa);
            if m >= need {
                margin = margin.min(m);
                continue;
            }
            let ends_out = (0..6).any(|i| {
                la[i].min(lb[i]) - need < lo || la[i].max(lb[i]) + need > hi || !la[i].is_finite()
            });
            if ends_out || evals >= DESCENT_BUDGET || top + 2 > stack.len() {
                return None;
            }
            let sm = 0.5 * (sa + sb);
            let qm: Pose = std::array::from_fn(|i| stop[i] + sm * d[i]);
            let lm = self.geometry.lengths(&qm);
            evals += 1;
            stack[top] = (sm, lm, sb, lb);
            stack[top + 1] = (sa, la, sm, lm);
            top += 2;
        }
        margin.is_finite().then_some(margin)
    }

    /// The descent certificate for brakes stopping at `span`: the present
    /// one if it covers them, a new one otherwise, `None` if none holds.
    fn descent_for(&self, span: &[Span; 6]) -> Option<DescentCert> {
        let stop: Pose = span.map(|s| s.stop);
        let r: Pose = span.map(|s| s.r);
        let d: Pose = std::array::from_fn(|i| stop[i] - self.descent.from[i]);
        let need = self.lip(&r);
        if self.lip(&d) + need <= self.descent.margin {
            return Some(self.descent);
        }
        self.certify_descent(&stop, need)
            .map(|margin| DescentCert { from: stop, margin })
    }

    /// Whether the actuator rates of a step to lengths `l` (finite
    /// differences with the last three ticks) are within their limits.
    fn rates_ok(&self, l: &[f64; 6]) -> bool {
        let a = &self.act;
        let [h0, h1, h2] = &self.history;
        let dt = self.dt;
        (0..6).all(|i| {
            let v = (l[i] - h0[i]) / dt;
            let acc = (l[i] - 2.0 * h0[i] + h1[i]) / (dt * dt);
            let jerk = (l[i] - 3.0 * h0[i] + 3.0 * h1[i] - h2[i]) / (dt * dt * dt);
            v.abs() <= a.velocity && acc.abs() <= a.acceleration && jerk.abs() <= a.jerk
        })
    }

    /// All six strokes within the usable stroke over the whole box of poses
    /// the axes pass through until the brake would stop them (a linear bound
    /// from the Jacobian at the box centre plus a curvature bound), the
    /// actuator rates of the next step within limits, and a certified line
    /// down to park from where the brakes stop.
    /// `Err` carries per actuator +1 (would pass the upper end), −1 (the
    /// lower end), 2 (a rate limit), 3 (no certified descent) or 0.
    #[allow(clippy::type_complexity)]
    fn actuators_ok(
        &self,
        l: &[f64; 6],
        span: &[Span; 6],
    ) -> Result<([(f64, f64); 6], DescentCert), [i8; 6]> {
        let a = &self.act;
        let (lo, hi) = (
            a.min_length_m + self.stroke_margin_m,
            a.max_length_m - self.stroke_margin_m,
        );
        let mut c = [0.0; 6];
        let mut r = [0.0; 6];
        for j in 0..6 {
            c[j] = 0.5 * (span[j].lo + span[j].hi);
            r[j] = 0.5 * (span[j].hi - span[j].lo);
        }
        let lc = self.geometry.lengths(&c);
        // Forward differences: the error (≤ h·|∂²l|/2 per unit radius) is
        // far below the curvature term added next.
        let h = 1e-6;
        let mut bound = [0.0; 6];
        for j in 0..6 {
            if r[j] == 0.0 {
                continue;
            }
            let mut q = c;
            q[j] += h;
            let lq = self.geometry.lengths(&q);
            for i in 0..6 {
                bound[i] += ((lq[i] - lc[i]) / h).abs() * r[j];
            }
        }
        let w = self.top_radius_m;
        let arm = r[0] + r[1] + r[2] + w * (r[3] + r[4] + r[5]);
        let rot = r[3] + r[4] + r[5];
        let curvature = 0.5 * (arm * arm / a.min_length_m + w * rot * rot) + 2.0 * h * arm;
        let h0 = &self.history[0];
        let mut cert = [(0.0, 0.0); 6];
        for i in 0..6 {
            cert[i] = (lc[i] - bound[i] - curvature, lc[i] + bound[i] + curvature);
        }
        // A candidate may not widen the certified stroke range beyond the
        // usable stroke, nor beyond what the present state already has
        // certified (so a platform resting near an end can move back).
        let mut fail = [0i8; 6];
        let rates = self.rates_ok(l);
        for i in 0..6 {
            // The present length counts as certified too: the brake's motion
            // after "stopped" (< 3e-6 per axis) is not in the certificate.
            let (c_lo, c_hi) = (self.cert[i].0.min(h0[i]), self.cert[i].1.max(h0[i]));
            let slack = self.stroke_slack();
            let allowed_hi = hi.max((c_hi + CERT_TOL).min(hi + slack));
            let allowed_lo = lo.min((c_lo - CERT_TOL).max(lo - slack));
            fail[i] = if cert[i].1 > allowed_hi {
                1
            } else if cert[i].0 < allowed_lo {
                -1
            } else if !rates {
                2
            } else {
                0
            };
        }
        if fail != [0; 6] {
            return Err(fail);
        }
        match self.descent_for(span) {
            Some(d) => Ok((cert, d)),
            None => Err([3; 6]),
        }
    }

    /// One tick. No allocation; bounded work (at most 2·6 + 2·6 braking
    /// checks of at most the brake bound's steps and two descent
    /// certificates of at most 48 length evaluations each; the brake's own
    /// check is reused from the tick that accepted the present state).
    pub fn step(&mut self, drive: Drive) -> GateReport {
        match drive {
            Drive::Track(t) => self.step_towards(|ax, s, i| ax.track_jerk(s, &t[i])),
            Drive::SoftStop => self.step_towards(|ax, s, _| {
                let j = ax.soft_jerk(s);
                (j, false)
            }),
            Drive::Brake => self.brake(),
            Drive::Plan(next) => self.step_plan(next),
            Drive::Descend(next) => {
                let l = self.geometry.lengths(&next.map(|s| s.p));
                let report = GateReport {
                    unproven: !self.rates_ok(&l),
                    ..GateReport::default()
                };
                self.state = *next;
                self.history = [l, self.history[0], self.history[1]];
                report
            }
        }
    }

    /// The brake's step: it follows the trajectory certified for the present
    /// state (span, strokes and descent unchanged).
    fn brake(&mut self) -> GateReport {
        let next: [AxisState; 6] = std::array::from_fn(|i| {
            self.axes[i].integrate(self.state[i], self.axes[i].brake_jerk(self.state[i]))
        });
        let l = self.geometry.lengths(&next.map(|s| s.p));
        let report = GateReport {
            braked_dofs: 0x3f,
            unproven: !self.rates_ok(&l),
            ..GateReport::default()
        };
        self.state = next;
        self.history = [l, self.history[0], self.history[1]];
        report
    }

    /// A planned state, accepted if it passes every check; the brake if not.
    fn step_plan(&mut self, next: &[AxisState; 6]) -> GateReport {
        let mut stop = [Span::default(); 6];
        for i in 0..6 {
            match self.axes[i].safe(next[i], self.state[i].p) {
                Some(s) => stop[i] = s,
                None => {
                    return GateReport {
                        plan_refused: true,
                        ..self.brake()
                    };
                }
            }
        }
        let l = self.geometry.lengths(&next.map(|s| s.p));
        match self.actuators_ok(&l, &stop) {
            Ok((cert, descent)) => {
                self.span = stop;
                self.cert = cert;
                self.descent = descent;
                self.state = *next;
                self.history = [l, self.history[0], self.history[1]];
                GateReport::default()
            }
            Err(_) => GateReport {
                plan_refused: true,
                ..self.brake()
            },
        }
    }

    /// One tick towards the jerks `want(axis, state, i)` gives (with whether
    /// a limit cut them), as closely as the checks allow.
    fn step_towards(
        &mut self,
        want: impl Fn(&Axis, AxisState, usize) -> (f64, bool),
    ) -> GateReport {
        let mut report = GateReport::default();
        let mut jb = [0.0; 6];
        let mut jd = [0.0; 6];
        let mut lam = [0.0; 6];
        // The brake's step and, for free, its span: the brake from the
        // present state follows the trajectory already checked for it.
        let mut brake = self.state;
        let mut next = self.state;
        let mut stop = self.span;
        for i in 0..6 {
            let ax = &self.axes[i];
            let s = self.state[i];
            jb[i] = ax.brake_jerk(s);
            brake[i] = ax.integrate(s, jb[i]);
            let (j, cut) = want(ax, s, i);
            jd[i] = j;
            if cut {
                report.limited_dofs |= 1 << i;
            }
            (lam[i], next[i], stop[i]) = (0.0, brake[i], self.span[i]);
            for l in [1.0, 0.5] {
                let n = ax.integrate(s, jb[i] + l * (jd[i] - jb[i]));
                if let Some(t) = ax.safe(n, s.p) {
                    (lam[i], next[i], stop[i]) = (l, n, t);
                    break;
                }
            }
            if lam[i] < 1.0 {
                report.limited_dofs |= 1 << i;
                report.braked_dofs |= 1 << i;
            }
        }
        let first = (next, stop);
        let lengths = |n: &[AxisState; 6]| self.geometry.lengths(&n.map(|s| s.p));
        let mut l_next = lengths(&next);
        let mut cert = self.actuators_ok(&l_next, &stop);
        if let Err(fail) = cert {
            report.actuator_limited = true;
            // First hold only the axes whose step pushes an actuator that is
            // at an end further out (the others go on: a platform against
            // one end can still wash out along the rest); then scale every
            // step back towards the brake.
            let pose = self.pose();
            let l0 = self.history[0];
            let mut hold = [false; 6];
            for (j, hj) in hold.iter_mut().enumerate() {
                let d = next[j].p - self.state[j].p;
                if d == 0.0 {
                    continue;
                }
                let mut q = pose;
                q[j] += d;
                let lq = self.geometry.lengths(&q);
                *hj = (0..6).any(|i| match fail[i] {
                    1 => lq[i] > l0[i],
                    -1 => lq[i] < l0[i],
                    2 => true,
                    _ => false,
                });
            }
            let any_hold = hold.iter().any(|h| *h) && !hold.iter().all(|h| *h);
            let tries: [(f64, bool); 4] = [(1.0, true), (0.5, true), (0.5, false), (0.0, false)];
            for (mu, masked) in tries {
                if masked && !any_hold {
                    continue;
                }
                for i in 0..6 {
                    let l = if masked && hold[i] { 0.0 } else { mu * lam[i] };
                    (next[i], stop[i]) = if l == lam[i] {
                        (first.0[i], first.1[i])
                    } else if l == 0.0 {
                        (brake[i], self.span[i])
                    } else {
                        let ax = &self.axes[i];
                        let s = self.state[i];
                        let n = ax.integrate(s, jb[i] + l * (jd[i] - jb[i]));
                        match ax.safe(n, s.p) {
                            Some(t) => (n, t),
                            None => (brake[i], self.span[i]),
                        }
                    };
                }
                if mu == 0.0 {
                    // The brake follows the trajectory certified last tick;
                    // its strokes and descent are that certificate's. Its
                    // rates rest on the load-time check that the DOF limits
                    // cannot drive an actuator past its own: count it if
                    // they do.
                    report.braked_dofs = 0x3f;
                    l_next = lengths(&next);
                    report.unproven |= !self.rates_ok(&l_next);
                    cert = Err([0; 6]);
                    break;
                }
                l_next = lengths(&next);
                cert = self.actuators_ok(&l_next, &stop);
                if cert.is_ok() {
                    break;
                }
            }
        }
        self.span = stop;
        if let Ok((c, d)) = cert {
            self.cert = c;
            self.descent = d;
        }
        self.state = next;
        self.history = [l_next, self.history[0], self.history[1]];
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn heave() -> AxisLimits {
        AxisLimits {
            min: -0.18,
            max: 0.18,
            velocity: 0.3,
            acceleration: 4.9,
            jerk: 250.0,
        }
    }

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
    fn stop_bounds_cover_the_worst_states_and_are_enforced() {
        let mut ax = Axis::new(heave(), 1e-3, 10.0);
        let b = ax.bounds();
        assert!(b.finite && b.brake > 10 && b.brake < 1000, "{b:?}");
        assert!(b.soft > b.brake / 2 && b.settle > 0, "{b:?}");
        let worst = AxisState {
            p: 0.0,
            v: ax.v_check,
            a: -ax.lim.acceleration,
        };
        let k = ax.stop_ticks(worst, false).flatten().expect("stops");
        assert!(k <= b.brake);
        ax.brake_max = b.brake as usize;
        assert!(ax.safe(worst, 0.0).is_some());
        // A bound shorter than the stop refuses the state.
        ax.brake_max = (k / 2) as usize;
        assert!(ax.safe(worst, 0.0).is_none());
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
