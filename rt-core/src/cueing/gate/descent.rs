//! The descent certificate: a straight line from where the brakes stop down
//! to park, certified to keep all six strokes inside the usable stroke (the
//! bound is derived in the gate's module doc).

use super::Gate;
use super::types::{DescentCert, Span};
use crate::cueing::geometry::Pose;

/// Length evaluations one descent certificate may spend.
const DESCENT_BUDGET: usize = 48;

impl Gate {
    /// The Lipschitz bound of the lengths for a pose change `d`:
    /// `|Δl| ≤ |Δx| + w·Σ|Δθ|` (module doc).
    #[inline]
    fn lip(&self, d: &Pose) -> f64 {
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            + self.top_radius_m * (d[3].abs() + d[4].abs() + d[5].abs())
    }

    /// The least distance of the lengths along the line from `stop` to park
    /// from the ends of the usable stroke, if it is at least
    /// `need` everywhere (module doc); `None` otherwise or when the budget
    /// runs out. No allocation.
    pub fn certify_descent(&self, stop: &Pose, need: f64) -> Option<f64> {
        let a = &self.act;
        let (lo, hi) = self.usable_stroke();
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
    pub(super) fn descent_for(&self, span: &[Span; 6]) -> Option<DescentCert> {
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
}
