//! The actuator check of a candidate step: all six strokes over the box of
//! poses its brakes pass through, the actuator rates of the step, and the
//! descent certificate from where the brakes stop.

use super::Gate;
use super::types::{DescentCert, Span};

/// Rounding allowance when a candidate is compared with the stroke range
/// certified for the present state: lets a platform at rest against the
/// band's end move back. It cannot accumulate past the usable stroke's
/// ends.
const CERT_TOL: f64 = 1e-9;

impl Gate {
    /// Whether the actuator rates of a step to lengths `l` (finite
    /// differences with the last three ticks) are within their limits.
    pub(super) fn rates_ok(&self, l: &[f64; 6]) -> bool {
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

    /// All six strokes within the band over the whole box of poses
    /// the axes pass through until the brake would stop them (a linear bound
    /// from the Jacobian at the box centre plus a curvature bound), the
    /// actuator rates of the next step within limits, and a certified line
    /// down to park from where the brakes stop.
    /// `Err` carries per actuator +1 (would pass the upper end), −1 (the
    /// lower end), 2 (a rate limit), 3 (no certified descent) or 0.
    #[allow(clippy::type_complexity)]
    pub(super) fn actuators_ok(
        &self,
        l: &[f64; 6],
        span: &[Span; 6],
    ) -> Result<([(f64, f64); 6], DescentCert), [i8; 6]> {
        let a = &self.act;
        let (lo, hi) = self.band();
        let (use_lo, use_hi) = self.usable_stroke();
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
        // band, nor beyond what the present state already has certified (so
        // a platform resting near an end can move back), and never beyond
        // the usable stroke.
        let mut fail = [0i8; 6];
        let rates = self.rates_ok(l);
        for i in 0..6 {
            // The present length counts as certified too: the brake's motion
            // after "stopped" (< 3e-6 per axis) is not in the certificate.
            let (c_lo, c_hi) = (self.cert[i].0.min(h0[i]), self.cert[i].1.max(h0[i]));
            let allowed_hi = hi.max((c_hi + CERT_TOL).min(use_hi));
            let allowed_lo = lo.min((c_lo - CERT_TOL).max(use_lo));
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
}
