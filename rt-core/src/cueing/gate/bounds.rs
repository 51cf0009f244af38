//! The stop bounds of an axis: how long its brake, its settling and its
//! soft stop can take from any accepted state, measured at construction.

use super::axis::Axis;
use super::types::{AxisState, REST_A, REST_V};

/// The longest stop the bounds are measured for, s; a brake that has not
/// stopped by then makes the profile unusable.
pub const LONGEST_STOP_S: f64 = 120.0;
/// …and at most this many ticks of simulation per measured stop.
const LONGEST_STOP_TICKS: f64 = 2.0e6;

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

impl Axis {
    /// Ticks of the longest stop measured.
    pub(super) fn longest(&self) -> u64 {
        (LONGEST_STOP_S / self.dt).min(LONGEST_STOP_TICKS) as u64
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
    pub(super) fn bounds(&self) -> StopBounds {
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

#[cfg(test)]
mod tests {
    use super::super::types::fixtures::heave;
    use super::*;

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
}
