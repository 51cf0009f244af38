//! Exact discretisation of linear time-invariant models, done once at load.
//!
//! For `M q'' + C q' + K q = e·u(t)` with state `x = [q; q']`:
//! `x' = A x + B u`, `A = [0 I; −M⁻¹K −M⁻¹C]`, `B = [0; M⁻¹e]`, and over one
//! tick `x_{k+1} = Φ x_k + g_k` with `Φ = exp(A·dt)` (Padé scaling and
//! squaring, nalgebra) and the input integral
//! `g_k = ∫_{t_k}^{t_{k+1}} exp(A(t_{k+1} − s)) B u(s) ds`.
//!
//! For a launch pulse of known shape and duration the `g_k` of every tick of
//! the pulse are precomputed (composite 8-point Gauss–Legendre over
//! sub-intervals short against ‖A‖, split exactly where the pulse ends inside
//! a tick). This is the hold matched to the force's shape: exact for the
//! shape itself, not a zero- or first-order approximation of it, and stable
//! at any dt because `Φ` is the exact transition of a stable system.

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// The model cannot be discretised.
#[derive(Debug, Error, PartialEq)]
pub enum DiscretiseError {
    /// The mass matrix is singular.
    #[error("the mass matrix is singular")]
    SingularMass,
    /// Matrix dimensions disagree.
    #[error("matrix dimensions disagree: {0}")]
    Dimensions(&'static str),
    /// The transition matrix is not finite (dt far too large for the model's rates).
    #[error("the transition matrix is not finite")]
    NonFinite,
    /// The system matrix has a non-finite entry, or its eigenvalues did not
    /// converge within a bounded number of iterations.
    #[error(
        "the linearised system has no eigenvalues (a value is not finite, or the decomposition did not converge)"
    )]
    NoEigenvalues,
}

/// Continuous state space `x' = A x + B u`.
#[derive(Clone, Debug)]
pub struct StateSpace {
    /// System matrix, 2n × 2n.
    pub a: DMatrix<f64>,
    /// Input column, 2n.
    pub b: DVector<f64>,
}

/// Builds the first-order form of `M q'' + C q' + K q = e·u`.
pub fn second_order_to_state_space(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    e: &DVector<f64>,
) -> Result<StateSpace, DiscretiseError> {
    let n = m.nrows();
    if m.ncols() != n || c.shape() != (n, n) || k.shape() != (n, n) || e.len() != n {
        return Err(DiscretiseError::Dimensions(
            "M, C, K must be n×n and e of length n",
        ));
    }
    let minv = m
        .clone()
        .try_inverse()
        .ok_or(DiscretiseError::SingularMass)?;
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * c));
    let mut b = DVector::zeros(2 * n);
    b.rows_mut(n, n).copy_from(&(&minv * e));
    Ok(StateSpace { a, b })
}

/// `exp(A·t)`.
pub fn transition(a: &DMatrix<f64>, t: f64) -> Result<DMatrix<f64>, DiscretiseError> {
    let phi = (a * t).exp();
    if phi.iter().all(|v| v.is_finite()) {
        Ok(phi)
    } else {
        Err(DiscretiseError::NonFinite)
    }
}

const GL_X: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 8] = [
    0.101_228_536_290_376_3,
    0.222_381_034_453_374_5,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Quadrature nodes for `∫_0^len exp(A(len − s)) B u(s) ds ≈ Σ v_i u(s_i)`:
/// returns `(s_i, v_i)` with the weights folded into `v_i`.
fn quadrature(ss: &StateSpace, len: f64) -> Result<Vec<(f64, DVector<f64>)>, DiscretiseError> {
    let norm = ss.a.iter().map(|v| v.abs()).fold(0.0, f64::max) * ss.a.nrows() as f64;
    let m = ((norm * len / 0.5).ceil() as usize).clamp(1, 100_000);
    let h = len / m as f64;
    // exp(A(len − s)) for s = l·h + h(1+ξ)/2 is E_h^(m−1−l) · exp(A·h(1−ξ)/2).
    let local: Vec<DVector<f64>> = GL_X
        .iter()
        .map(|x| transition(&ss.a, h * (1.0 - x) / 2.0).map(|e| e * &ss.b))
        .collect::<Result<_, _>>()?;
    let e_h = transition(&ss.a, h)?;
    let mut nodes = Vec::with_capacity(8 * m);
    let mut power = DMatrix::identity(ss.a.nrows(), ss.a.nrows());
    for l in (0..m).rev() {
        for (i, x) in GL_X.iter().enumerate() {
            let s = l as f64 * h + h * (1.0 + x) / 2.0;
            nodes.push((s, &power * &local[i] * (GL_W[i] * h / 2.0)));
        }
        power = &e_h * &power;
    }
    Ok(nodes)
}

/// The input integrals `g_j`, j = 0 … ⌈T/dt⌉ − 1, of a pulse `u(t)` acting on
/// `[0, T)` and starting at a tick boundary, for ticks of `dt` seconds.
pub fn pulse_input_integrals(
    ss: &StateSpace,
    dt: f64,
    duration: f64,
    u: &dyn Fn(f64) -> f64,
) -> Result<Vec<DVector<f64>>, DiscretiseError> {
    let ticks = (duration / dt).ceil() as usize;
    let full = quadrature(ss, dt)?;
    let mut out = Vec::with_capacity(ticks);
    for j in 0..ticks {
        let t0 = j as f64 * dt;
        let t_end = t0 + dt;
        let g = if t_end <= duration {
            full.iter().fold(DVector::zeros(ss.b.len()), |acc, (s, v)| {
                acc + v * u(t0 + s)
            })
        } else {
            // The pulse ends inside this tick: integrate [t0, T], carry to t_end.
            let len = duration - t0;
            let part = quadrature(ss, len)?;
            let g_t = part.iter().fold(DVector::zeros(ss.b.len()), |acc, (s, v)| {
                acc + v * u(t0 + s)
            });
            transition(&ss.a, t_end - duration)? * g_t
        };
        out.push(g);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One mass on a spring and damper: compare with the closed-form response.
    #[test]
    fn rectangular_pulse_response_matches_closed_form() {
        let (m, c, k) = (2.0, 0.0, 8.0); // ω = 2 rad/s, undamped
        let ss = second_order_to_state_space(
            &DMatrix::from_element(1, 1, m),
            &DMatrix::from_element(1, 1, c),
            &DMatrix::from_element(1, 1, k),
            &DVector::from_element(1, 1.0),
        )
        .expect("state space");
        let dt = 0.003;
        let duration = 0.1; // ends inside tick 33
        let g = pulse_input_integrals(&ss, dt, duration, &|_| 1.0).expect("integrals");
        let phi = transition(&ss.a, dt).expect("phi");
        let mut x = DVector::zeros(2);
        for j in 0..100 {
            x = &phi * x + g.get(j).cloned().unwrap_or_else(|| DVector::zeros(2));
        }
        let t = 100.0 * dt;
        let w: f64 = 2.0;
        // Step of height 1/k from 0 to T, then free: q = (cos ω(t−T) − cos ωt)/k.
        let q = ((w * (t - duration)).cos() - (w * t).cos()) / k;
        assert!((x[0] - q).abs() < 1e-13, "{} vs {}", x[0], q);
    }

    #[test]
    fn singular_mass_is_an_error() {
        let z = DMatrix::zeros(1, 1);
        let r = second_order_to_state_space(&z, &z, &z, &DVector::from_element(1, 1.0));
        assert_eq!(r.err(), Some(DiscretiseError::SingularMass));
    }
}
