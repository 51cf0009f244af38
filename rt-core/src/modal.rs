//! Eigen-analysis of a linearised model (`launchsim modes`): natural
//! frequencies, damping ratios and the coordinate that dominates each mode.
//!
//! The eigenvalues λ of the first-order system `A = [0 I; −M⁻¹K −M⁻¹C]` come
//! in complex pairs for oscillatory modes (ωn = |λ|, ζ = −Re λ / |λ|) and as
//! real values for overdamped motion (time constant −1/λ). Each mode's shape
//! is found by inverse iteration; its dominant coordinate is the one holding
//! the largest share of `Mᵢᵢ |vᵢ|²`, a share of the modal kinetic energy that is
//! comparable across coordinates of different units.

use nalgebra::{Complex, DMatrix, DVector};

use crate::discrete::{self, DiscretiseError};
use crate::model::LinearisedModel;

/// One mode (or one real pole) of the linearised model.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue, 1/s.
    pub eigenvalue: Complex<f64>,
    /// Undamped natural frequency |λ|/2π, Hz.
    pub natural_frequency_hz: f64,
    /// Damping ratio −Re λ / |λ| (1 for a real pole).
    pub damping_ratio: f64,
    /// Whether the mode oscillates (complex pair).
    pub oscillatory: bool,
    /// Index of the dominant coordinate.
    pub dominant: usize,
    /// Its share of the mode's kinetic energy, 0…1.
    pub dominant_share: f64,
}

/// Iterations a bounded decomposition may take (QR sweeps; a 16×16 matrix
/// converges in a few dozen).
pub const MAX_DECOMPOSITION_ITERATIONS: usize = 10_000;

/// The eigenvalues of `a`, bounded: `None` for a matrix with a non-finite
/// entry or one whose Schur decomposition does not converge within
/// [`MAX_DECOMPOSITION_ITERATIONS`] (nalgebra's unbounded
/// `complex_eigenvalues` loops forever on a NaN: issue 29 found a loader
/// spinning on a NaN in a WW-4 profile).
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<DVector<Complex<f64>>> {
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, MAX_DECOMPOSITION_ITERATIONS)
        .map(|s| s.complex_eigenvalues())
}

/// The singular values of `a`, bounded as [`eigenvalues`] is.
pub fn singular_values(a: &DMatrix<f64>) -> Option<DVector<f64>> {
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    nalgebra::linalg::SVD::try_new(
        a.clone(),
        false,
        false,
        f64::EPSILON,
        MAX_DECOMPOSITION_ITERATIONS,
    )
    .map(|s| s.singular_values)
}

/// The modes of `model`, slowest first; one entry per complex pair.
pub fn modes(model: &LinearisedModel) -> Result<Vec<Mode>, DiscretiseError> {
    let n = model.mass.nrows();
    let ss = discrete::second_order_to_state_space(
        &model.mass,
        &model.damping,
        &model.stiffness,
        &DVector::zeros(n),
    )?;
    let a = ss.a;
    let eig = eigenvalues(&a).ok_or(DiscretiseError::NoEigenvalues)?;
    let ac: DMatrix<Complex<f64>> = a.map(|v| Complex::new(v, 0.0));
    let mut out = Vec::new();
    for lambda in eig.iter().copied() {
        if lambda.im < -1e-9 * lambda.norm().max(1.0) {
            continue; // keep one of each conjugate pair
        }
        let shift = lambda
            + Complex::new(
                1e-9 * lambda.norm().max(1e-3),
                1e-9 * lambda.norm().max(1e-3),
            );
        let shifted = &ac - DMatrix::<Complex<f64>>::identity(2 * n, 2 * n) * shift;
        let lu = shifted.lu();
        let mut v = DVector::<Complex<f64>>::from_element(2 * n, Complex::new(1.0, 0.3));
        for _ in 0..3 {
            if let Some(next) = lu.solve(&v) {
                let norm = next.norm();
                if norm > 0.0 && norm.is_finite() {
                    v = next / Complex::new(norm, 0.0);
                }
            }
        }
        let energy: Vec<f64> = (0..n)
            .map(|i| model.mass[(i, i)] * v[i].norm_sqr())
            .collect();
        let total: f64 = energy.iter().sum();
        let (dominant, share) = energy
            .iter()
            .enumerate()
            .map(|(i, e)| (i, if total > 0.0 { e / total } else { 0.0 }))
            .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        let wn = lambda.norm();
        out.push(Mode {
            eigenvalue: lambda,
            natural_frequency_hz: wn / (2.0 * std::f64::consts::PI),
            damping_ratio: if wn > 0.0 { -lambda.re / wn } else { 1.0 },
            oscillatory: lambda.im.abs() > 1e-9 * wn.max(1.0),
            dominant,
            dominant_share: share,
        });
    }
    out.sort_by(|x, y| x.natural_frequency_hz.total_cmp(&y.natural_frequency_hz));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_decoupled_oscillators_give_their_own_frequencies_and_damping() {
        // m = 1, k = (2π·1 Hz)², ζ = 0.1; and m = 2, k = 2·(2π·5 Hz)², ζ = 0.05.
        let w1 = 2.0 * std::f64::consts::PI;
        let w2 = 10.0 * std::f64::consts::PI;
        let m = DMatrix::from_diagonal(&DVector::from_row_slice(&[1.0, 2.0]));
        let k = DMatrix::from_diagonal(&DVector::from_row_slice(&[w1 * w1, 2.0 * w2 * w2]));
        let c = DMatrix::from_diagonal(&DVector::from_row_slice(&[
            2.0 * 0.1 * w1,
            2.0 * 2.0 * 0.05 * w2,
        ]));
        let lm = LinearisedModel {
            coordinates: vec!["a".into(), "b".into()],
            mass: m,
            damping: c,
            stiffness: k,
        };
        let modes = modes(&lm).expect("modes");
        assert_eq!(modes.len(), 2);
        assert!((modes[0].natural_frequency_hz - 1.0).abs() < 1e-9);
        assert!((modes[0].damping_ratio - 0.1).abs() < 1e-9);
        assert_eq!(modes[0].dominant, 0);
        assert!((modes[1].natural_frequency_hz - 5.0).abs() < 1e-9);
        assert!((modes[1].damping_ratio - 0.05).abs() < 1e-9);
        assert_eq!(modes[1].dominant, 1);
        assert!(modes[1].dominant_share > 0.999);
    }
}
