//! Whether the mounts' control loop is stable with given gains: the system
//! linearised about its rest (the pack full, and empty: the two ends of a
//! salvo), the servos' lag included, its eigenvalues computed. Used at
//! load and for every gain or mode command before it is accepted (off the
//! tick: it allocates).
//!
//! With an ideal servo the loop is the mounts stiffened and damped by
//! `1 − k_s2`: unstable for `k_s2 ≥ 1`. A lagging servo turns the same
//! displacement feedback into a phase lag at the mounts' frequency, which
//! lowers the bound; the eigenvalues say where.

use nalgebra::DMatrix;

use super::isolation::{Gains, IsolationMode};
use super::launcher::{A, B, Y};
use super::system::{SysState, System};

/// The least damping a mode must keep: its eigenvalue's real part below
/// `−MARGIN` 1/s (`assumed:`: a mode that decays slower than e-fold in 10 s
/// is not a vibro-isolation).
pub const MARGIN_PER_S: f64 = 0.1;

/// The least-damped mode of the loop: (real part 1/s, frequency Hz).
pub fn least_damped(sys: &System, s: &SysState) -> (f64, f64) {
    let lagging = sys.params().servo.time_constant_s > 0.0;
    let coords = [Y, A, B];
    let n = 6 + if lagging { 2 } else { 0 };
    let pack = |x: &[f64], base: &SysState| {
        let mut s = *base;
        for (k, &c) in coords.iter().enumerate() {
            s.q[c] = x[k];
            s.qd[c] = x[3 + k];
        }
        if lagging {
            s.u = [x[6], x[7]];
        }
        s
    };
    let rates = |x: &[f64]| -> Vec<f64> {
        let (qd, qdd, ud) = sys.state_rates(&pack(x, s));
        let mut r: Vec<f64> = coords.iter().map(|&c| qd[c]).collect();
        r.extend(coords.iter().map(|&c| qdd[c]));
        if lagging {
            r.extend(ud);
        }
        r
    };
    let x0 = vec![0.0; n];
    let scale = [1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e-5, 1e-6, 1e-6];
    let mut jac = DMatrix::zeros(n, n);
    for j in 0..n {
        let (mut hi, mut lo) = (x0.clone(), x0.clone());
        hi[j] += scale[j];
        lo[j] -= scale[j];
        let (rh, rl) = (rates(&hi), rates(&lo));
        for i in 0..n {
            jac[(i, j)] = (rh[i] - rl[i]) / (2.0 * scale[j]);
        }
    }
    // Bounded: a NaN in the profile must not hang the loader (issue 29).
    let Some(eig) = rt_core::modal::eigenvalues(&jac) else {
        return (f64::NAN, 0.0);
    };
    eig.iter()
        .map(|l| (l.re, l.im.abs() / std::f64::consts::TAU))
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

/// `Ok` if the loop with `gains` in `mode` is stable with the pack full
/// and empty; else the reason, naming the gains and the growing mode.
pub fn check(sys: &System, mode: IsolationMode, gains: [Gains; 2]) -> Result<(), String> {
    if mode != IsolationMode::Active {
        // The servos hold still: passive mounts, stable by their positive
        // stiffness and damping (the profile's checks).
        return Ok(());
    }
    for (what, loaded) in [("full", u32::MAX), ("empty", 0)] {
        let mut s = sys.at_rest();
        s.mode = mode;
        s.gains = gains;
        s.loaded &= loaded;
        let (re, hz) = least_damped(sys, &s);
        if re.is_nan() {
            return Err(format!(
                "the loop's linearisation is not finite (pack {what}): a value of the profile is not finite or absurd"
            ));
        }
        if re >= -MARGIN_PER_S {
            // Verdict first and short: an event's text keeps 95 bytes.
            let g = short;
            return Err(format!(
                "unstable, pack {what}: {hz:.1} Hz mode {} {re:.2}/s; k_s1 {}/{}, k_s2 {}/{}; servo lag {} s",
                if re > 0.0 { "grows" } else { "barely decays" },
                g(gains[0].carrier),
                g(gains[1].carrier),
                g(gains[0].platform),
                g(gains[1].platform),
                sys.params().servo.time_constant_s
            ));
        }
    }
    Ok(())
}

/// The gains' whole check: the linearised loop ([`check`], pack full and
/// empty) and then the loop with its limits ([`super::settle::check`]: the
/// servos' rate and stroke, the mounts' stops), which the linearisation
/// cannot see. `salvo_interval_s` is the fire control's (the worst launch).
/// The verdict names the gains first.
pub fn check_gains(sys: &System, gains: [Gains; 2], salvo_interval_s: f64) -> Result<(), String> {
    check(sys, IsolationMode::Active, gains)?;
    super::settle::check(sys, gains, salvo_interval_s).map_err(|e| {
        format!(
            "k_s2 {}/{} {e}",
            short(gains[0].platform),
            short(gains[1].platform)
        )
    })
}

/// A gain as the verdicts print it: four decimals at most, no trailing
/// zeros, no `-0`.
fn short(v: f64) -> String {
    let t = format!("{v:.4}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".to_string()
    } else {
        t.to_string()
    }
}

/// A `set-isolation` command's setting, checked before it is sent: the
/// mode known; the gains, if given, finite, within ±50 and, in the active
/// mode, a loop that is stable and settles with its limits
/// ([`check_gains`]; checked whatever the mode: a later mode-only command
/// may switch to active with them, and the refusal says so). A mode-only
/// setting keeps gains that were checked when they were set.
pub fn check_setting(
    sys: &System,
    salvo_interval_s: f64,
    setting: &rt_core::command::IsolationSetting,
) -> Result<(), String> {
    let Some(mode) = IsolationMode::from_code(setting.mode) else {
        return Err(format!(
            "isolation mode {} is not passive (0), active (1) or off-faulted (2)",
            setting.mode
        ));
    };
    let Some(g) = setting.gains() else {
        return Ok(());
    };
    let names = ["k_s1 front", "k_s1 rear", "k_s2 front", "k_s2 rear"];
    if let Some((n, v)) = names
        .iter()
        .zip(g)
        .find(|(_, v)| !(v.is_finite() && v.abs() <= 50.0))
    {
        return Err(format!(
            "gain {n} {v}: must be a finite number in [-50, 50]"
        ));
    }
    let gains = super::isolation::device_gains(g);
    check_gains(sys, gains, salvo_interval_s).map_err(|e| match mode {
        IsolationMode::Active => e,
        // Kept for a later switch to active, which would use them.
        m => format!("{e}; refused with {} too: active would use them", m.name()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ww4::launcher::ThrustReaction;
    use crate::ww4::system::tests::params;

    fn gains(k2: f64) -> [Gains; 2] {
        [Gains {
            carrier: -1.0,
            platform: k2,
        }; 2]
    }

    #[test]
    fn the_ideal_servo_is_stable_below_one_and_unstable_above() {
        let sys =
            System::new(params(ThrustReaction::Guide, IsolationMode::Active)).expect("stands");
        assert!(check(&sys, IsolationMode::Active, gains(-2.0)).is_ok());
        assert!(check(&sys, IsolationMode::Active, gains(0.9)).is_ok());
        let e = check(&sys, IsolationMode::Active, gains(1.2)).expect_err("unstable");
        assert!(
            e.starts_with("unstable") && e.contains("k_s2 1.2/1.2"),
            "{e}"
        );
        // It fits an event's 95-byte text whole, even with long gains.
        let e = check(&sys, IsolationMode::Active, gains(1.0 + 0.1 + 0.2)).expect_err("unstable");
        assert!(e.len() <= 95, "{} bytes: {e}", e.len());
        // Passive and faulted modes are not the loop's.
        assert!(check(&sys, IsolationMode::Passive, gains(5.0)).is_ok());
    }

    #[test]
    fn a_command_s_setting_is_checked_mode_gains_and_loop() {
        use rt_core::command::IsolationSetting;
        let sys =
            System::new(params(ThrustReaction::Guide, IsolationMode::Active)).expect("stands");
        assert!(check_setting(&sys, 0.5, &IsolationSetting::new(1, None)).is_ok());
        assert!(
            check_setting(
                &sys,
                0.5,
                &IsolationSetting::new(0, Some([-1.0, -1.0, -2.0, -2.0]))
            )
            .is_ok()
        );
        let e = check_setting(&sys, 0.5, &IsolationSetting::new(3, None)).expect_err("mode");
        assert!(e.contains("isolation mode 3"), "{e}");
        let e = check_setting(
            &sys,
            0.5,
            &IsolationSetting::new(1, Some([f64::NAN, 0.0, 0.0, 0.0])),
        )
        .expect_err("nan");
        assert!(e.contains("k_s1 front NaN"), "{e}");
        // Unstable gains are refused even with the passive mode asked for.
        let e = check_setting(
            &sys,
            0.5,
            &IsolationSetting::new(0, Some([-1.0, -1.0, 1.5, 1.5])),
        )
        .expect_err("unstable");
        assert!(e.contains("unstable"), "{e}");
        assert!(
            e.contains("refused with passive too: active would use them"),
            "{e}"
        );
    }

    #[test]
    fn gains_the_linearisation_passes_are_refused_once_they_cycle_naming_k_s2_in_95_bytes() {
        // k_s2 = −3 with the bundled servo (2 ms, 0.5 m/s): the linearised
        // loop is stable, the loop with its rate limit cycles.
        let (sys, g) = crate::ww4::settle::tests::lagging(-3.0);
        assert!(check(&sys, IsolationMode::Active, g).is_ok());
        let full = check_gains(&sys, g, 0.5).expect_err("refused");
        assert!(full.starts_with("k_s2 -3/-3 cycles: from "), "{full}");
        assert!(full.len() <= 95, "{} bytes: {full}", full.len());
        let (sys, g) = crate::ww4::settle::tests::lagging(-0.5);
        assert_eq!(check_gains(&sys, g, 0.5), Ok(()));
    }

    #[test]
    fn a_lagging_servo_lowers_the_bound() {
        let mut p = params(ThrustReaction::Guide, IsolationMode::Active);
        p.servo.time_constant_s = 0.02;
        let sys = System::new(p).expect("stands");
        // Stable with the ideal servo, unstable with a 20 ms lag.
        let e = check(&sys, IsolationMode::Active, gains(-8.0)).expect_err("lag");
        assert!(e.contains("servo lag 0.02 s"), "{e}");
        assert!(check(&sys, IsolationMode::Active, gains(-0.5)).is_ok());
        let ideal =
            System::new(params(ThrustReaction::Guide, IsolationMode::Active)).expect("stands");
        assert!(check(&ideal, IsolationMode::Active, gains(-8.0)).is_ok());
        // The passive mounts' modes decay (the linearisation's sanity).
        let (re, hz) = least_damped(&ideal, &ideal.at_rest());
        assert!(re < 0.0 && hz > 1.0, "{re} {hz}");
    }
}
