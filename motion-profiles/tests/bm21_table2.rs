//! Seed 000's Table 2 (the bounce angle θ at 0.121 s after each of 5 shots,
//! for salvo delays Ts from 0.40 to 0.60 s) against the vertical model alone
//! with the three-phase firing force, shots superposed (without the per-shot
//! mass update it is linear and time-invariant). The first calibration
//! study, session 3; the profile's force comes from the full model's fit,
//! `tests/bm21_calibration.rs`, which superseded it. The exhaust phase's
//! peak and duration (which the paper does not give) are calibrated here by
//! least squares; F_k is fitted with them and must land in the paper's
//! 6-8 kN. A calibration study, step 2 of issue 6: it finds F_k 6.4 kN, an
//! RMS error of 10 % of the table's, σ smallest at Ts = 0.52 s where the
//! paper has 0.50 s (the model's pitch mode is 2.6 % slower than the one
//! Table 2 implies, which moves the optimum by the same share), and an
//! exhaust force of the sign opposite to the paper's description (open).

use motion_profiles::bm21::firing::FiringForce;
use motion_profiles::bm21::vertical::{VerticalParams, generalised_force};
use nalgebra::DVector;

use motion_profiles::bm21::TABLE_2;

const DT: f64 = 1e-3;

/// θ(t) of one shot of `force`, ticks 0..n, by exact discretisation.
fn single_shot(force: &FiringForce, n: usize) -> Vec<f64> {
    let p = VerticalParams::table_1();
    let (m, c, k) = p.matrices();
    let (phi, beta) = (25f64.to_radians(), 30f64.to_radians());
    // Unit force along the tube (towards the muzzle), at tube 1's point.
    let u = [phi.cos() * beta.cos(), -phi.cos() * beta.sin(), phi.sin()];
    let q = generalised_force([-2.18, -0.715, 1.255], u);
    let e = DVector::from_vec(q.to_vec());
    let ss = rt_core::discrete::second_order_to_state_space(&m, &c, &k, &e).expect("ss");
    let tr = rt_core::discrete::transition(&ss.a, DT).expect("Φ");
    let g = rt_core::discrete::pulse_input_integrals(&ss, DT, force.duration_s(), &|t| {
        force.along_tube(t)
    })
    .expect("integrals");
    let mut x = DVector::<f64>::zeros(10);
    let mut out = Vec::with_capacity(n);
    for j in 0..n {
        out.push(x[1]);
        x = &tr * &x;
        if let Some(gj) = g.get(j) {
            x += gj;
        }
    }
    out
}

/// Table 2's quantities from a single-shot response by superposition: θ at
/// 0.121 s after shot k (k = 0..4) for delay ts.
fn bounce(h: &[f64], ts: f64) -> [f64; 5] {
    let step = (ts / DT).round() as usize;
    let at = 121;
    std::array::from_fn(|k| (0..=k).map(|i| h[at + (k - i) * step]).sum())
}

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (
        m,
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
    )
}

#[test]
fn the_calibrated_force_reproduces_table_2_and_its_best_delay() {
    let base = FiringForce {
        f_k_n: 1.0,
        t_k_s: 0.025,
        // assumed: the guide phase's reaction, "not large": 10 % of F_k
        // falling to 5 % (scaled with F_k in the fit).
        f_c1_n: 0.10,
        f_c2_n: 0.05,
        t_c_s: 0.121,
        f_e_n: 1.0,
        t_e_s: 0.2,
    };
    let n = 121 + 4 * 600 + 10;
    let mut best: Option<(f64, f64, f64, f64)> = None;
    for te_ms in (40..=400).step_by(10) {
        let f = FiringForce {
            t_e_s: te_ms as f64 * 1e-3,
            ..base
        };
        let (launch, exhaust) = f.parts();
        let (hl, he) = (single_shot(&launch, n), single_shot(&exhaust, n));
        // Least squares for (F_k, F_e) over all 55 table values.
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (ts, row) in TABLE_2 {
            let (l, e) = (bounce(&hl, ts), bounce(&he, ts));
            for k in 0..5 {
                let y = row[k] * 1e-3;
                a11 += l[k] * l[k];
                a12 += l[k] * e[k];
                a22 += e[k] * e[k];
                b1 += l[k] * y;
                b2 += e[k] * y;
            }
        }
        let det = a11 * a22 - a12 * a12;
        let fk = (b1 * a22 - b2 * a12) / det;
        let fe = (a11 * b2 - a12 * b1) / det;
        let mut ss = 0.0;
        for (ts, row) in TABLE_2 {
            let (l, e) = (bounce(&hl, ts), bounce(&he, ts));
            for k in 0..5 {
                ss += (fk * l[k] + fe * e[k] - row[k] * 1e-3).powi(2);
            }
        }
        let rms = (ss / 55.0).sqrt();
        if best.is_none_or(|b| rms < b.3) {
            best = Some((f.t_e_s, fk, fe, rms));
        }
    }
    let (te, fk, fe, rms) = best.expect("fit");
    let data_rms = (TABLE_2
        .iter()
        .flat_map(|(_, r)| r.iter())
        .map(|v| (v * 1e-3).powi(2))
        .sum::<f64>()
        / 55.0)
        .sqrt();
    eprintln!(
        "fit: T_e {te:.3} s, F_k {fk:.0} N, F_e {fe:.0} N, rms {rms:.3e} rad of {data_rms:.3e} rad"
    );
    // Rebuild the calibrated single-shot response and the sweep.
    let f = FiringForce {
        f_k_n: fk,
        f_c1_n: 0.10 * fk,
        f_c2_n: 0.05 * fk,
        f_e_n: fe,
        t_e_s: te,
        ..base
    };
    let h = single_shot(&f, n);
    let mut rows = Vec::new();
    for (ts, row) in TABLE_2 {
        let b = bounce(&h, ts);
        let (m, sd) = mean_sd(&b[1..]);
        let (pm, psd) = mean_sd(&row[1..]);
        eprintln!(
            "Ts {ts:.2}: model {:?} mean {:.3} sd {:.3} | paper mean {pm:.3} sd {psd:.3}",
            b.map(|v| (v * 1e6).round() / 1e3),
            m * 1e3,
            sd * 1e3
        );
        rows.push((ts, sd));
    }
    assert!(
        (6000.0..=8000.0).contains(&fk),
        "F_k {fk} N outside the paper's 6-8 kN"
    );
    assert!(rms < 0.35 * data_rms, "rms {rms} of {data_rms}");
    let (ts_best, _) = rows
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("rows");
    // The paper's optimum is 0.50 s; this model's is one grid step later
    // (see the module documentation).
    assert!((ts_best - 0.52).abs() < 0.001, "σ smallest at Ts {ts_best}");
    assert!(fe < 0.0, "the open sign question: {fe}");
}
