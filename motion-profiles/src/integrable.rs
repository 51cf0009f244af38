//! Whether a profile's model can be integrated at its step: the models
//! stepped by classical RK4 (BM-21, AGS-17, WW-4; the MFU is discretised
//! exactly) stay stable only while every mode's `|λ|·h` is inside RK4's
//! stability region (2.78 on the real axis, 2.83 on the imaginary one). A
//! profile whose stiffnesses and dampings make a mode faster than its step
//! resolves is refused at load, naming the step's key and the keys that
//! make the mode (the profile fuzzer found a gun on a damper of 5.6·10⁶
//! N·s/m, |λh| ≈ 44, that faulted at its first shot).
//!
//! The WW-4's mounts' end stops are not in the linearisation (they act
//! only past the travel): their own frequency on the platform's share of
//! mass is checked the same way.

use rt_core::modal;

use crate::check::ProfileError;
use crate::profile::{ModelProfile, Profile};

/// The largest `|λ|·h` accepted (RK4's real-axis bound less 10 %).
pub const RK4_LIMIT: f64 = 2.5;

/// `Ok` if every linearised mode of `profile`'s model is resolved by its
/// RK4 step; `Err` naming the step's key, the mode and the keys that make it.
pub fn check(file: &str, profile: &Profile) -> Result<(), ProfileError> {
    let (h_s, key, shown, makers) = match &profile.model {
        ModelProfile::Mfu(_) => return Ok(()),
        ModelProfile::Bm21(p) => {
            let substeps = ((p.sim.dt_ns as f64 / 5e5).round()).max(1.0);
            (
                p.sim.dt_ns as f64 * 1e-9 / substeps,
                "sim.dt_ns",
                format!("{} ns", p.sim.dt_ns),
                "vehicle.suspension_stiffness_n_m, vehicle.suspension_damping_n_s_m, vehicle.tyre_stiffness_n_m, vehicle.tyre_damping_n_s_m, tyres.relaxation_length_long_m, tyres.relaxation_length_lat_m, tyres.carcass_damping_ratio, vehicle.front_axle_mass_kg, vehicle.front_axle_roll_inertia_kg_m2",
            )
        }
        ModelProfile::Ags17(p) => {
            let i = &p.integration;
            let (us, key) = [
                (i.rest_step_us, "integration.rest_step_us"),
                (i.cycle_step_us, "integration.cycle_step_us"),
                (i.shot_step_us, "integration.shot_step_us"),
            ]
            .into_iter()
            .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a });
            (
                us * 1e-6,
                key,
                format!("{us} µs"),
                "ground.horizontal_stiffness_n_per_m, ground.vertical_stiffness_n_per_m, ground.horizontal_damping_n_s_per_m, ground.vertical_damping_n_s_per_m, gunner.stiffness_n_per_m, gunner.damping_n_s_per_m, gun.mass_kg, gun.inertia_kg_m2",
            )
        }
        ModelProfile::Ww4(p) => {
            let h = (p.integration.step_us * 1e-6).min(p.sim.dt_ns as f64 * 1e-9);
            let stops = p.mounts.stops();
            // A mount on its stop carries about half the platform.
            let m_share = 0.5 * (p.platform.mass_kg + p.guide.mass_kg);
            let k = stops.stiffness_n_per_m
                + p.mounts.stiffness_n_per_m[0].max(p.mounts.stiffness_n_per_m[1]);
            let c = stops.damping_n_s_per_m;
            let lambda = (k / m_share).sqrt() + c / m_share;
            if lambda * h > RK4_LIMIT {
                return Err(ProfileError::Invalid {
                    file: file.to_string(),
                    key: "integration.step_us".into(),
                    value: format!("{} µs", p.integration.step_us),
                    why: format!(
                        "a mount on its end stop (mounts.stop_stiffness_n_per_m, mounts.stop_damping_n_s_per_m, on about half of platform.mass_kg and guide.mass_kg) moves at |λ| ≈ {lambda:.0} 1/s: RK4 needs a step of at most {:.1} µs (|λ|·h ≤ {RK4_LIMIT})",
                        RK4_LIMIT / lambda * 1e6
                    ),
                });
            }
            (
                h,
                "integration.step_us",
                format!("{} µs", p.integration.step_us),
                "mounts.stiffness_n_per_m, mounts.damping_n_s_per_m, guide.joint_stiffness_n_m_per_rad, guide.joint_damping_n_m_s_per_rad, platform.mass_kg, platform.pitch_inertia_kg_m2, guide.mass_kg, guide.pitch_inertia_kg_m2, isolation.platform_gain",
            )
        }
    };
    let lin = crate::linearised(profile).map_err(|e| ProfileError::Invalid {
        file: file.to_string(),
        key: key.into(),
        value: shown.clone(),
        why: format!("the model cannot be linearised to check its step: {e}"),
    })?;
    let modes = modal::modes(&lin).map_err(|e| ProfileError::Invalid {
        file: file.to_string(),
        key: key.into(),
        value: shown.clone(),
        why: format!("the model's modes cannot be computed to check its step: {e} ({makers})"),
    })?;
    let Some(fast) = modes
        .iter()
        .max_by(|a, b| a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm()))
    else {
        return Ok(());
    };
    let lambda = fast.eigenvalue.norm();
    if lambda * h_s > RK4_LIMIT {
        return Err(ProfileError::Invalid {
            file: file.to_string(),
            key: key.into(),
            value: shown,
            why: format!(
                "the model's fastest linearised mode ({:.1} Hz, |λ| = {lambda:.0} 1/s) needs an RK4 step of at most {:.1} µs to stay stable (|λ|·h ≤ {RK4_LIMIT}); or lower what makes it fast ({makers})",
                fast.natural_frequency_hz,
                RK4_LIMIT / lambda * 1e6
            ),
        });
    }
    Ok(())
}
