//! The exact bound of what the brake still moves after "stopped", from the
//! eigen-decomposition of its linear region as a discrete system.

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
pub(super) struct Residue {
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
    pub(super) fn new(k1: f64, k2: f64, dt: f64) -> Self {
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
    pub(super) fn range(&self, v: f64, a: f64, p2: f64) -> (f64, f64) {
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
