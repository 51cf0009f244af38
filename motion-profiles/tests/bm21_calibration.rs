//! The firing force calibrated on the full BM-21 model against seed 000's
//! Table 2 (bounce angle θ at 0.121 s after each of 5 shots, from the
//! equilibrium of the vehicle as it then is, for Ts = 0.40-0.60 s).
//!
//! The vertical motion is linear in the force's amplitudes even with the
//! per-shot mass update (time-varying, but linear in q) and does not feel
//! the horizontal motion, so each case is θ = θ_w + F_k θ_k + F_e θ_e: θ_w
//! the rockets' weight leaving at each exit, θ_k the unit braking and guide
//! phases (guide 10 % → 5 % of F_k), θ_e the unit exhaust phase. Least
//! squares over the 55 values, for exhaust durations T_e on a grid, with
//! F_k held in the paper's 6-8 kN: the optimum is at the bound, 8 kN (free,
//! the fit takes ~13 kN), T_e = 0.145 s, F_e = −10.9 kN (towards the
//! muzzle: the open sign question, NOTES.md), RMS 2.6·10⁻⁴ rad (12 % of the
//! table's). The profile carries exactly
//! these values; this test fails if the model or the profile drift from
//! them.

use motion_profiles::bm21::model::{Bm21Model, Bm21Params};
use rt_core::model::{Model, ModelOutput};

use motion_profiles::bm21::TABLE_2;

/// The bounce angle as each of 5 rounds leaves its tube, Ts apart.
fn salvo(p: &Bm21Params, ts: f64) -> [f64; 5] {
    let mut m = Bm21Model::new(p.clone());
    let mut out = ModelOutput::default();
    let delay = (ts * 1000.0).round() as u64;
    let mut got = Vec::new();
    for tick in 0..(4 * delay + 200) {
        if tick % delay == 0 && tick / delay < 5 {
            m.fire().expect("fire");
        }
        m.step(&mut out);
        while m.take_round_exit().is_some() {
            got.push(m.bounce_angle());
        }
        if got.len() == 5 {
            break;
        }
    }
    std::array::from_fn(|k| got[k])
}

fn with_force(p: &Bm21Params, fk: f64, fe: f64, te: f64) -> Bm21Params {
    let mut q = p.clone();
    q.force.f_k_n = fk;
    q.force.f_c1_n = 0.10 * fk;
    q.force.f_c2_n = 0.05 * fk;
    q.force.f_e_n = fe;
    q.force.t_e_s = te;
    q
}

/// A fit: (free F_k, its F_e), F_e with F_k held at the bound, and that
/// constrained fit's RMS error, rad.
type Fit = ((f64, f64), f64, f64);

/// The fit at exhaust duration `te` with F_k held at `fk_bound`.
fn fit(te: f64, fk_bound: f64) -> Fit {
    let p = Bm21Params::seed_000(1_000_000);
    let unit = 1000.0;
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut rows = Vec::new();
    for (ts, row) in TABLE_2 {
        let w = salvo(&with_force(&p, 0.0, 0.0, te), ts);
        let l = salvo(&with_force(&p, unit, 0.0, te), ts);
        let e = salvo(&with_force(&p, 0.0, unit, te), ts);
        let l: [f64; 5] = std::array::from_fn(|k| (l[k] - w[k]) / unit);
        let e: [f64; 5] = std::array::from_fn(|k| (e[k] - w[k]) / unit);
        for k in 0..5 {
            let y = row[k] * 1e-3 - w[k];
            a11 += l[k] * l[k];
            a12 += l[k] * e[k];
            a22 += e[k] * e[k];
            b1 += l[k] * y;
            b2 += e[k] * y;
        }
        rows.push((w, l, e, row));
    }
    let det = a11 * a22 - a12 * a12;
    let free = ((b1 * a22 - b2 * a12) / det, (a11 * b2 - a12 * b1) / det);
    let fe = (b2 - fk_bound * a12) / a22;
    let mut ss = 0.0;
    for (w, l, e, row) in &rows {
        for k in 0..5 {
            ss += (w[k] + fk_bound * l[k] + fe * e[k] - row[k] * 1e-3).powi(2);
        }
    }
    (free, fe, (ss / 55.0).sqrt())
}

#[test]
fn the_profiles_force_is_the_least_squares_fit_of_table_2_on_the_full_model() {
    let p = Bm21Params::seed_000(1_000_000);
    let profile = motion_profiles::load("bm21").expect("bundled");
    let motion_profiles::ModelProfile::Bm21(b) = &profile.model else {
        panic!("bm21 profile")
    };
    assert_eq!(b.params(1_000_000).force, p.force, "profile = seed_000()");
    let fk = 8000.0; // the paper's upper bound, where the fit stops
    assert_eq!(p.force.f_k_n, fk);
    let data_rms = (TABLE_2
        .iter()
        .flat_map(|(_, r)| r.iter())
        .map(|v| (v * 1e-3).powi(2))
        .sum::<f64>()
        / 55.0)
        .sqrt();
    // The calibrated duration is the grid's best, its neighbours worse.
    let fits: Vec<(f64, Fit)> = [0.140, 0.145, 0.150]
        .into_iter()
        .map(|te| (te, fit(te, fk)))
        .collect();
    for (te, ((ffk, ffe), fe, rms)) in &fits {
        eprintln!(
            "T_e {te:.3} s: free F_k {ffk:.0} N, F_e {ffe:.0} N; F_k {fk:.0} N: F_e {fe:.0} N, rms {rms:.3e} rad of {data_rms:.3e}"
        );
    }
    let (te, ((free_fk, _), fe, rms)) = fits[1];
    assert_eq!(p.force.t_e_s, te);
    assert!(fits[0].1.2 > rms && fits[2].1.2 > rms, "{fits:?}");
    // The profile's F_e is the fit's, to the newton.
    assert!(
        (p.force.f_e_n - fe).abs() < 1.0,
        "{} vs {fe}",
        p.force.f_e_n
    );
    // The free fit would leave the paper's range: the bound is active.
    assert!(free_fk > 8000.0, "{free_fk}");
    // Within 12 % of the table's RMS (the vertical-only fit of
    // tests/bm21_table2.rs: 10 %; without the centre of gravity's shift
    // the full model fits to 9.9 % — the paper's Table 2 may not have it
    // as this model does, or its lever arms differ).
    assert!(rms < 0.12 * data_rms, "rms {rms:.3e} of {data_rms:.3e}");
}
