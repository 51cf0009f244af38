//! Planned moves: the platform's way to neutral when it engages and its way
//! down to park after a park or an e-stop has stopped it.
//!
//! A planned move goes along the straight line from one pose to another in
//! pose space, every degree of freedom moving together: pose
//! `q(s) = from + s·(to − from)` with the path coordinate `s` going from 0 to
//! 1 along a symmetric, jerk-limited S-curve ([`Profile`]). Each DOF then
//! moves monotonically from its start to its end value (it is never driven
//! away from where it is going), and its velocity, acceleration and jerk are
//! `ṡ·dᵢ`, `s̈·dᵢ`, `s⃛·dᵢ`: within a share of that DOF's limits by the
//! choice of the path's limits ([`line_profile`]). The share is chosen at
//! load ([`fit_share`]) so that every actuator's velocity, acceleration and
//! jerk stay within their limits on *any* such line (the bounds below do not
//! depend on the line or the profile), so a plan keeps every DOF and
//! actuator limit by construction, and its duration grows with every
//! distance |dᵢ|: the longest move of the workspace bounds them all. Its
//! strokes are certified by the gate before it starts ([`super::gate`]).
//!
//! The S-curve has whole-tick segments (jerk `+j` for `nj` ticks, 0 for
//! `na`, `−j` for `nj`, 0 for `nv` of cruise, then the mirror image), so
//! integrating it exactly tick by tick gives the continuous curve's samples
//! and ends exactly at rest. Its segment times are the time-optimal ones
//! for the limits, rounded up to ticks, and stretched to a minimum duration
//! where one is asked for (engage and park ramps); rounding up and
//! stretching only lower the peaks (below), so the limits hold after it.
//!
//! Actuator rates along a line, for actuator `i` with leg vector `u(s)`
//! (base joint to top joint) and length `l = |u|`: the top joints lie within
//! `w` of the platform origin, so with translation `Δx` and ZYX angles `Δθ`
//! per unit `s`, `|u'| ≤ A1 = |Δx| + w·Σ|Δθ|`, `|u''| ≤ A2 = w·(Σ|Δθ|)²`,
//! `|u'''| ≤ A3 = w·(Σ|Δθ|)³`; differentiating `l² = u·u` three times gives
//! `|l'| ≤ A1`, `|l''| ≤ 2A1²/l + A2`, `|l'''| ≤ 6A1A2/l + A3 + 6A1³/l²`,
//! and the actuator's rates are `l̇ = l'ṡ`, `l̈ = l''ṡ² + l's̈`,
//! `l⃛ = l'''ṡ³ + 3l''ṡs̈ + l's⃛`. Every product such as `A1·ṡ` is a sum of
//! DOF rates (`|ẋ| + w·Σ|θ̇|`), so the per-DOF limits bound them all
//! ([`actuator_rate_bounds`]).

use super::gate::{ActuatorLimits, AxisLimits, AxisState};
use super::geometry::Pose;

/// Limits of the path coordinate `s ∈ [0, 1]`: |ṡ|, |s̈|, |s⃛| (1/s, 1/s², 1/s³).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathLimits {
    /// Velocity, 1/s.
    pub v: f64,
    /// Acceleration, 1/s².
    pub a: f64,
    /// Jerk, 1/s³.
    pub j: f64,
}

/// A symmetric jerk-limited S-curve from `s = 0` to `s = 1` at rest, in
/// whole ticks: `+j` for `nj` ticks, 0 for `na`, `−j` for `nj`, 0 for `nv`,
/// `−j` for `nj`, 0 for `na`, `+j` for `nj`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    nj: u64,
    na: u64,
    nv: u64,
    j: f64,
    dt: f64,
}

/// Longest planned move, ticks (a bound on the work of building one).
const MAX_PLAN_TICKS: f64 = 1e9;

impl Profile {
    /// The fastest profile within `l` at tick `dt` (s), stretched to at
    /// least `min_ticks`; `None` if the limits are not finite and positive or
    /// the move would take more than 10⁹ ticks.
    pub fn new(l: PathLimits, dt: f64, min_ticks: u64) -> Option<Self> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(l.v) && ok(l.a) && ok(l.j) && ok(dt)) {
            return None;
        }
        let (v, a, jm) = (l.v, l.a, l.j);
        // Time-optimal segment times for a unit distance.
        let mut tj = (a / jm).min((v / jm).sqrt());
        let mut ta = (v / (jm * tj) - tj).max(0.0);
        let vp = jm * tj * (tj + ta);
        let d_acc = vp * (2.0 * tj + ta);
        let tv = if d_acc <= 1.0 {
            (1.0 - d_acc) / vp
        } else {
            // The distance is reached before the velocity limit: no cruise.
            let tj3 = (0.5 / jm).cbrt();
            if jm * tj3 <= a {
                tj = tj3;
                ta = 0.0;
            } else {
                tj = a / jm;
                ta = 0.5 * (-3.0 * tj + (tj * tj + 4.0 / a).sqrt()).max(0.0);
            }
            0.0
        };
        let ticks = |t: f64| (t / dt).ceil();
        let (nj, na, nv) = (ticks(tj).max(1.0), ticks(ta), ticks(tv));
        let total = 4.0 * nj + 2.0 * na + nv;
        if total.is_nan() || total > MAX_PLAN_TICKS {
            return None;
        }
        let p = Self::with_ticks(nj as u64, na as u64, nv as u64, dt);
        Some(p.stretched(min_ticks))
    }

    fn with_ticks(nj: u64, na: u64, nv: u64, dt: f64) -> Self {
        let (tj, ta, tv) = (nj as f64 * dt, na as f64 * dt, nv as f64 * dt);
        // Unit distance: s(T) = j·tj·(tj + ta)·(2tj + ta + tv) = 1.
        let j = 1.0 / (tj * (tj + ta) * (2.0 * tj + ta + tv));
        Self { nj, na, nv, j, dt }
    }

    /// The same shape with every segment at least `k = min_ticks / ticks`
    /// times as long (rounded up): peaks fall by at least k, k², k³.
    pub fn stretched(self, min_ticks: u64) -> Self {
        let n = self.ticks();
        if n >= min_ticks {
            return self;
        }
        let k = min_ticks as f64 / n as f64;
        let up = |m: u64| (m as f64 * k).ceil() as u64;
        Self::with_ticks(up(self.nj).max(1), up(self.na), up(self.nv), self.dt)
    }

    /// Duration, ticks.
    pub fn ticks(&self) -> u64 {
        4 * self.nj + 2 * self.na + self.nv
    }

    /// Peak |ṡ|, |s̈|, |s⃛|.
    pub fn peaks(&self) -> PathLimits {
        let (tj, ta, tv) = (
            self.nj as f64 * self.dt,
            self.na as f64 * self.dt,
            self.nv as f64 * self.dt,
        );
        PathLimits {
            v: self.j * tj * (tj + ta),
            a: self.j * tj,
            j: self.j,
        }
        .max_with(1.0 / (2.0 * tj + ta + tv))
    }

    /// The jerk of tick `k` (0 from the end on).
    #[inline]
    fn jerk_at(&self, k: u64) -> f64 {
        let (nj, na, nv, j) = (self.nj, self.na, self.nv, self.j);
        let mut k = k;
        for (n, jj) in [
            (nj, j),
            (na, 0.0),
            (nj, -j),
            (nv, 0.0),
            (nj, -j),
            (na, 0.0),
            (nj, j),
        ] {
            if k < n {
                return jj;
            }
            k -= n;
        }
        0.0
    }
}

impl PathLimits {
    // The velocity peak computed both ways (they agree to rounding): keep
    // the larger, so that a check against it is conservative.
    fn max_with(self, v: f64) -> Self {
        Self {
            v: self.v.max(v),
            ..self
        }
    }
}

/// Fractions of the limits a planned move may use: velocity, acceleration,
/// jerk (of every DOF).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Share {
    /// Of the velocity limits.
    pub v: f64,
    /// Of the acceleration limits.
    pub a: f64,
    /// Of the jerk limits.
    pub j: f64,
}

impl Share {
    /// Every fraction times `c`.
    pub fn times(self, c: f64) -> Self {
        Self {
            v: self.v * c,
            a: self.a * c,
            j: self.j * c,
        }
    }
}

/// Bounds on every actuator's |velocity|, |acceleration| and |jerk| during
/// any straight move whose DOFs stay within `share` of their limits (module
/// doc: the leg-length derivatives times the path rates, written with the
/// DOF rates, so they hold for every line and every profile), for top joints
/// within `w` of the platform origin and legs no shorter than `l_min`.
pub fn actuator_rate_bounds(dof: &[AxisLimits; 6], share: Share, w: f64, l_min: f64) -> [f64; 3] {
    let t = |f: &dyn Fn(&AxisLimits) -> f64| (0..3).map(|i| f(&dof[i]).powi(2)).sum::<f64>().sqrt();
    let r = |f: &dyn Fn(&AxisLimits) -> f64| (3..6).map(|i| f(&dof[i])).sum::<f64>();
    let (vt, vr) = (t(&|l| share.v * l.velocity), r(&|l| share.v * l.velocity));
    let (at, ar) = (
        t(&|l| share.a * l.acceleration),
        r(&|l| share.a * l.acceleration),
    );
    let (jt, jr) = (t(&|l| share.j * l.jerk), r(&|l| share.j * l.jerk));
    // |u'|·ṡ, |u'|·s̈, |u'|·s⃛ (A1 times the path rates), |u''|·ṡ² = w·vr².
    let (p1v, p1a, p1j) = (vt + w * vr, at + w * ar, jt + w * jr);
    let v = p1v;
    let a = 2.0 * p1v * p1v / l_min + w * vr * vr + p1a;
    let j = 6.0 * p1v * (w * vr * vr) / l_min
        + w * vr * vr * vr
        + 6.0 * p1v.powi(3) / (l_min * l_min)
        + 6.0 * p1v * p1a / l_min
        + 3.0 * w * vr * ar
        + p1j;
    [v, a, j]
}

/// `share` scaled down (by halving steps, then bisection) until
/// [`actuator_rate_bounds`] are within the actuator limits; `None` if even
/// a thousandth of it is too much.
pub fn fit_share(
    dof: &[AxisLimits; 6],
    act: &ActuatorLimits,
    share: Share,
    w: f64,
) -> Option<Share> {
    let fits = |c: f64| {
        let [v, a, j] = actuator_rate_bounds(dof, share.times(c), w, act.min_length_m);
        v <= act.velocity && a <= act.acceleration && j <= act.jerk
    };
    if fits(1.0) {
        return Some(share);
    }
    let (mut lo, mut hi) = (1e-3, 1.0);
    if !fits(lo) {
        return None;
    }
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if fits(m) {
            lo = m;
        } else {
            hi = m;
        }
    }
    Some(share.times(lo))
}

/// The profile of a straight move by `d` (m, rad): the fastest within
/// `share` of every DOF limit, lasting at least `min_ticks`. Its duration
/// grows with every |dᵢ|. `None` when it would last over 10⁹ ticks. A zero
/// move is four ticks at the target.
pub fn line_profile(
    d: &Pose,
    dof: &[AxisLimits; 6],
    share: Share,
    dt: f64,
    min_ticks: u64,
) -> Option<Profile> {
    let mut l = PathLimits {
        v: f64::INFINITY,
        a: f64::INFINITY,
        j: f64::INFINITY,
    };
    for (di, lim) in d.iter().zip(dof) {
        let m = di.abs();
        if m > 0.0 {
            l.v = l.v.min(share.v * lim.velocity / m);
            l.a = l.a.min(share.a * lim.acceleration / m);
            l.j = l.j.min(share.j * lim.jerk / m);
        }
    }
    if !l.v.is_finite() {
        // Nothing moves.
        return Some(Profile::with_ticks(1, 0, 0, dt).stretched(min_ticks));
    }
    Profile::new(l, dt, min_ticks)
}

/// A planned straight move under way: where it goes and how far it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinePlan {
    from: Pose,
    to: Pose,
    profile: Profile,
    k: u64,
    s: AxisState,
    /// The furthest path coordinate reached, in [0, 1]: positions follow it,
    /// so rounding in the integration can never move a DOF back or past
    /// its end (by 1e-16 of the move).
    reached: f64,
}

impl LinePlan {
    /// A move from rest at `from` to rest at `to` along `profile`.
    pub fn new(from: Pose, to: Pose, profile: Profile) -> Self {
        Self {
            from,
            to,
            profile,
            k: 0,
            s: AxisState::default(),
            reached: 0.0,
        }
    }

    /// Whether it has arrived.
    pub fn done(&self) -> bool {
        self.k >= self.profile.ticks()
    }

    /// The axis states one tick on, without advancing (exact integration
    /// of the path coordinate; the last tick lands exactly on `to` at rest).
    pub fn peek(&self) -> [AxisState; 6] {
        let (s, k) = self.advanced();
        self.states(&s, k, s.p.clamp(self.reached, 1.0))
    }

    /// Advances one tick and returns the axis states there.
    pub fn advance(&mut self) -> [AxisState; 6] {
        let (s, k) = self.advanced();
        self.s = s;
        self.k = k;
        self.reached = s.p.clamp(self.reached, 1.0);
        self.states(&s, k, self.reached)
    }

    fn advanced(&self) -> (AxisState, u64) {
        if self.done() {
            return (self.s, self.k);
        }
        let dt = self.profile.dt;
        let j = self.profile.jerk_at(self.k);
        let s = self.s;
        (
            AxisState {
                p: s.p + dt * (s.v + dt * (0.5 * s.a + dt * j / 6.0)),
                v: s.v + dt * (s.a + 0.5 * dt * j),
                a: s.a + dt * j,
            },
            self.k + 1,
        )
    }

    fn states(&self, s: &AxisState, k: u64, at: f64) -> [AxisState; 6] {
        let end = k >= self.profile.ticks();
        std::array::from_fn(|i| {
            if end {
                AxisState {
                    p: self.to[i],
                    v: 0.0,
                    a: 0.0,
                }
            } else {
                let d = self.to[i] - self.from[i];
                AxisState {
                    p: self.from[i] + at * d,
                    v: s.v * d,
                    a: s.a * d,
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(p: &Profile) -> Vec<AxisState> {
        let mut plan = LinePlan::new([0.0; 6], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0], *p);
        (0..p.ticks()).map(|_| plan.advance()[0]).collect()
    }

    #[test]
    fn a_profile_ends_exactly_at_rest_within_its_limits() {
        let dt = 1e-3;
        for l in [
            PathLimits {
                v: 1.0,
                a: 5.0,
                j: 50.0,
            },
            PathLimits {
                v: 100.0,
                a: 5.0,
                j: 50.0,
            },
            PathLimits {
                v: 100.0,
                a: 1000.0,
                j: 50.0,
            },
            PathLimits {
                v: 0.05,
                a: 1e4,
                j: 1e6,
            },
        ] {
            let p = Profile::new(l, dt, 0).expect("profile");
            let pk = p.peaks();
            assert!(
                pk.v <= l.v * (1.0 + 1e-12) && pk.a <= l.a * (1.0 + 1e-12) && pk.j <= l.j,
                "{l:?}: {pk:?}"
            );
            let states = run(&p);
            let mut prev = AxisState::default();
            let mut s_prev_raw = 0.0;
            for (k, s) in states.iter().enumerate() {
                assert!(s.v >= -1e-12, "tick {k}: s never goes back ({s:?})");
                assert!(s.v <= pk.v * (1.0 + 1e-9) && s.a.abs() <= pk.a * (1.0 + 1e-9));
                assert!(((s.a - prev.a) / dt).abs() <= pk.j * (1.0 + 1e-9));
                assert!(s.p >= s_prev_raw - 1e-15);
                s_prev_raw = s.p;
                prev = *s;
            }
            let last = states.last().expect("ticks");
            assert_eq!((last.p, last.v, last.a), (1.0, 0.0, 0.0));
            // Landing exactly on the end is no jump: the last tick's jerk
            // from the state before it arrives there to rounding.
            let b = states[states.len() - 2];
            let j = p.j;
            let end_p = b.p + dt * (b.v + dt * (0.5 * b.a + dt * j / 6.0));
            let end_v = b.v + dt * (b.a + 0.5 * dt * j);
            let end_a = b.a + dt * j;
            assert!(
                (end_p - 1.0).abs() < 1e-12
                    && end_v.abs() < 1e-9
                    && end_a.abs() < 1e-6 * j.max(1.0),
                "{l:?}: {end_p} {end_v} {end_a}"
            );
        }
    }

    #[test]
    fn stretching_lowers_every_peak_by_its_power() {
        let l = PathLimits {
            v: 2.0,
            a: 10.0,
            j: 100.0,
        };
        let p = Profile::new(l, 1e-3, 0).expect("profile");
        let q = p.stretched(3 * p.ticks());
        let (a, b) = (p.peaks(), q.peaks());
        assert!(q.ticks() >= 3 * p.ticks());
        assert!(b.v <= a.v / 3.0 * (1.0 + 1e-12));
        assert!(b.a <= a.a / 9.0 * (1.0 + 1e-12));
        assert!(b.j <= a.j / 27.0 * (1.0 + 1e-12));
    }

    #[test]
    fn a_line_keeps_every_dof_limit_and_the_fitted_share_every_actuator_limit() {
        let lim = AxisLimits {
            min: -0.3,
            max: 0.3,
            velocity: 0.3,
            acceleration: 4.9,
            jerk: 250.0,
        };
        let act = ActuatorLimits {
            min_length_m: 0.7,
            max_length_m: 1.0,
            velocity: 0.4,
            acceleration: 8.0,
            jerk: 300.0,
        };
        let share = Share {
            v: 0.95,
            a: 0.5,
            j: 0.25,
        };
        let fitted = fit_share(&[lim; 6], &act, share, 0.56).expect("fits");
        assert!(
            fitted.v < share.v,
            "the actuators are the slower: {fitted:?}"
        );
        let [v, a, j] = actuator_rate_bounds(&[lim; 6], fitted, 0.56, act.min_length_m);
        assert!(v <= act.velocity && a <= act.acceleration && j <= act.jerk);
        let d = [0.1, -0.05, -0.3, 0.2, 0.1, -0.3];
        let p = line_profile(&d, &[lim; 6], fitted, 1e-3, 0).expect("profile");
        let pk = p.peaks();
        for di in d {
            assert!(pk.v * di.abs() <= fitted.v * lim.velocity * (1.0 + 1e-12));
            assert!(pk.a * di.abs() <= fitted.a * lim.acceleration * (1.0 + 1e-12));
            assert!(pk.j * di.abs() <= fitted.j * lim.jerk * (1.0 + 1e-12));
        }
        // Longer in every component: no shorter.
        let far = d.map(|x| 1.5 * x);
        let q = line_profile(&far, &[lim; 6], fitted, 1e-3, 0).expect("profile");
        assert!(q.ticks() >= p.ticks());
        // A zero move is four ticks at the target.
        let z = line_profile(&[0.0; 6], &[lim; 6], fitted, 1e-3, 0).expect("zero");
        assert_eq!(z.ticks(), 4);
    }

    #[test]
    fn limits_that_would_take_forever_give_no_plan() {
        let l = PathLimits {
            v: 1e-12,
            a: 1.0,
            j: 1.0,
        };
        assert!(Profile::new(l, 1e-3, 0).is_none());
        assert!(
            Profile::new(
                PathLimits {
                    v: f64::NAN,
                    a: 1.0,
                    j: 1.0
                },
                1e-3,
                0
            )
            .is_none()
        );
    }
}
