//! Numbers in messages, in their shortest form.

/// A value for a message: shortest form, rounded to 9 significant digits
/// (so that 21° read back from radians prints as 21).
pub fn show(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let digits = 9 - (v.abs().log10().floor() as i32 + 1);
    let scale = 10f64.powi(digits.clamp(-300, 300));
    let r = (v * scale).round() / scale;
    if (1e-6..1e15).contains(&r.abs()) {
        format!("{r}")
    } else {
        format!("{v:e}")
    }
}
