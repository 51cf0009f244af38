//! Whether a profile's model can be integrated at its step: the models
//! stepped by classical RK4 (BM-21, AGS-17, WW-4; the MFU is discretised
//! exactly) stay stable only while every mode's `|λ|·h` is inside RK4's
//! stability region (2.78 on the real axis, 2.83 on the imaginary one). A
//! profile whose stiffnesses and dampings make a mode faster than its step
//! resolves is refused at load, naming the step's key and the keys that
//! make the mode (the profile fuzzer found a gun on a damper of 5.6·10⁶
//! N·s/m, |λh| ≈ 44, that faulted at its first shot). Each model's profile
//! says what its step is ([`Rk4Step`]); the WW-4's mounts' end stops, which
//! the linearisation does not hold, are its `validate`'s.

use rt_core::modal;
use rt_core::model::LinearisedModel;

use crate::check::ProfileError;

/// The largest `|λ|·h` accepted (RK4's real-axis bound less 10 %).
pub const RK4_LIMIT: f64 = 2.5;

/// A model's RK4 step as its profile sets it.
#[derive(Clone, Debug, PartialEq)]
pub struct Rk4Step {
    /// The step, s.
    pub h_s: f64,
    /// The key that sets it.
    pub key: &'static str,
    /// Its value as the file writes it, with the unit.
    pub shown: String,
    /// The keys whose stiffnesses, dampings and masses make the fast modes.
    pub makers: &'static str,
}

/// `Ok` if every mode of `lin` is resolved by `step`; `Err` naming the
/// step's key, the fastest mode and the keys that make it.
pub fn check(file: &str, step: &Rk4Step, lin: &LinearisedModel) -> Result<(), ProfileError> {
    let refuse = |why: String| ProfileError::Invalid {
        file: file.to_string(),
        key: step.key.into(),
        value: step.shown.clone(),
        why,
    };
    let modes = modal::modes(lin).map_err(|e| {
        refuse(format!(
            "the model's modes cannot be computed to check its step: {e} ({})",
            step.makers
        ))
    })?;
    let Some(fast) = modes
        .iter()
        .max_by(|a, b| a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm()))
    else {
        return Ok(());
    };
    let lambda = fast.eigenvalue.norm();
    if lambda * step.h_s > RK4_LIMIT {
        return Err(refuse(format!(
            "the model's fastest linearised mode ({:.1} Hz, |λ| = {lambda:.0} 1/s) needs an RK4 step of at most {:.1} µs to stay stable (|λ|·h ≤ {RK4_LIMIT}); or lower what makes it fast ({})",
            fast.natural_frequency_hz,
            RK4_LIMIT / lambda * 1e6,
            step.makers
        )));
    }
    Ok(())
}

/// The same bound for one stiffness `k` N/m and damping `c` N·s/m on a
/// mass `m` kg (a contact the linearisation does not hold): its `|λ|`.
pub fn contact_rate(k: f64, c: f64, m: f64) -> f64 {
    (k / m).sqrt() + c / m
}
