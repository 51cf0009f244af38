//! The shaped stop law shared by the brake and the soft stop of a park, and
//! the shares of the limits they apply it within.

/// Share of the jerk limit the brake's switching curve plans with (the
/// rest is margin for its tracking).
pub(super) const CURVE_JERK: f64 = 0.7;
/// Soft stop (park): at most this share of the acceleration limit…
pub(super) const SOFT_ACCELERATION: f64 = 0.5;
/// …and of the jerk limit.
pub(super) const SOFT_JERK: f64 = 0.25;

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
pub(super) fn stop_law(v: f64, a: f64, ka: f64, k: f64, jc: f64, a_lim: f64) -> f64 {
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
