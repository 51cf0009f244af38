//! The coupled BM-21 model (vertical + horizontal on tyres, RK4 sub-steps,
//! per-shot mass update) as the executive drives it: at rest it stays at
//! rest; one shot's pitch response decays as the model's own least-damped
//! pitch mode predicts; a 5-round salvo at Ts = 0.5 s gives Table 2's
//! bounce angles to within the calibration's accuracy; 40 rounds, then no
//! more until a reset.

use motion_profiles::bm21::model::{Bm21Model, Bm21Params, TUBES};
use rt_core::frame::STANDARD_GRAVITY_M_PER_S2;
use rt_core::modal::modes;
use rt_core::model::{Model, ModelOutput, ModelRefusal};

const DT_NS: u64 = 1_000_000;

fn model() -> Bm21Model {
    Bm21Model::new(Bm21Params::seed_000(DT_NS))
}

#[test]
fn at_standstill_without_firing_it_stays_exactly_at_rest() {
    let mut m = model();
    let mut out = ModelOutput::default();
    for _ in 0..10_000 {
        m.step(&mut out);
    }
    assert_eq!(m.state(), Default::default(), "no drift");
    assert!(out.is_finite());
    assert_eq!(
        out.truck.specific_force_m_per_s2,
        [0.0, 0.0, STANDARD_GRAVITY_M_PER_S2]
    );
    assert_eq!(out.truck.position_m, [0.0; 3]);
}

#[test]
fn one_shot_decays_as_the_least_damped_pitch_mode_predicts() {
    let mut m = model();
    let ms = modes(&m.linearised()).expect("modes");
    let pitch = ms
        .iter()
        .filter(|x| x.oscillatory && x.dominant == 1)
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .expect("an oscillatory pitch mode")
        .clone();
    let mut out = ModelOutput::default();
    m.fire().expect("fire");
    let mut theta = Vec::new();
    for _ in 0..4000 {
        m.step(&mut out);
        theta.push(m.bounce_angle());
    }
    // Extremes about the new equilibrium after the force has ended (0.24 s)
    // and the fast modes died.
    let mut peaks = Vec::new();
    for k in 600..theta.len() - 1 {
        if theta[k].abs() > theta[k - 1].abs() && theta[k].abs() >= theta[k + 1].abs() {
            peaks.push((k as f64 * 1e-3, theta[k]));
        }
    }
    assert!(peaks.len() >= 6, "{peaks:?}");
    let half: Vec<f64> = peaks.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let f_sim = 1.0 / (2.0 * half.iter().sum::<f64>() / half.len() as f64);
    let f_mode = pitch.natural_frequency_hz * (1.0 - pitch.damping_ratio.powi(2)).sqrt();
    assert!(
        (f_sim - f_mode).abs() < 0.03 * f_mode,
        "{f_sim} Hz vs mode {f_mode} Hz"
    );
    let delta = (peaks[0].1 / peaks[2].1).abs().ln();
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    assert!(
        (zeta - pitch.damping_ratio).abs() < 0.15 * pitch.damping_ratio,
        "ζ {zeta} vs mode {}",
        pitch.damping_ratio
    );
    assert_eq!(m.fired(), 1);
}

#[test]
fn a_five_round_salvo_at_half_a_second_gives_table_2s_bounce_angles() {
    let mut m = model();
    let mut out = ModelOutput::default();
    let ts = 500; // ticks
    let mut got = Vec::new();
    for k in 0..(4 * ts + 200) {
        if k % ts == 0 && k / ts < 5 {
            m.fire().expect("fire");
        }
        m.step(&mut out);
        // θ at 0.121 s after each shot: the frame of tick k+1 describes
        // t = (k+1)·dt.
        if (k + 1) % ts == 121 && (k + 1) / ts < 5 {
            got.push(m.bounce_angle());
        }
    }
    // Table 2, Ts = 0.50 s, × 10⁻³ rad, against the force calibrated on
    // this model over the whole table (tests/bm21_calibration.rs: RMS
    // 0.26·10⁻³ rad; here shot 5 is 0.30 off). Shot 1 is the worst: at its exit the rocket's weight
    // leaves the vehicle, moving the equilibrium the angle is measured from
    // by ~0.37·10⁻³ rad, which the table's constant 0.206 does not show.
    let paper = [0.206, -2.201, -2.574, -1.971, -1.426];
    eprintln!(
        "model {:?}",
        got.iter().map(|v| v * 1e3).collect::<Vec<_>>()
    );
    assert_eq!(got.len(), 5);
    for (k, (g, p)) in got.iter().zip(paper).enumerate() {
        let tol = if k == 0 { 0.2 } else { 0.35 };
        assert!(
            (g * 1e3 - p).abs() < tol,
            "shot {}: {} vs {p} (×10⁻³ rad)",
            k + 1,
            g * 1e3
        );
    }
}

#[test]
fn forty_rounds_then_none_until_a_reset() {
    let mut m = model();
    let mut out = ModelOutput::default();
    for _ in 0..TUBES {
        m.fire().expect("a round");
        for _ in 0..300 {
            m.step(&mut out);
        }
    }
    assert_eq!(m.fire(), Err(ModelRefusal::NoRoundsLeft));
    assert!(m.state_is_finite());
    // The vehicle is 40 × 66.6 kg lighter: it stands higher than at the start.
    for _ in 0..5000 {
        m.step(&mut out);
    }
    assert!(
        out.truck.position_m[2] > 0.0,
        "rises as it unloads: {}",
        out.truck.position_m[2]
    );
    m.reset();
    assert_eq!(m.fired(), 0);
    m.fire().expect("reloaded");
}

#[test]
fn half_millisecond_sub_steps_agree_with_a_tenth() {
    let run = |substeps: u32| {
        let mut p = Bm21Params::seed_000(DT_NS);
        p.substeps = substeps;
        let mut m = Bm21Model::new(p);
        let mut out = ModelOutput::default();
        m.fire().expect("fire");
        (0..2000)
            .map(|_| {
                m.step(&mut out);
                (m.pitch(), out.truck.position_m[1])
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(2), run(10));
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.0.abs()));
    let worst = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x.0 - y.0).abs()));
    assert!(
        worst < 1e-3 * scale,
        "pitch differs by {worst:e} of {scale:e}"
    );
    let sway = b.iter().fold(0.0f64, |m, x| m.max(x.1.abs()));
    let dsway = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x.1 - y.1).abs()));
    assert!(dsway < 1e-3 * sway, "sway differs by {dsway:e} of {sway:e}");
}

#[test]
fn each_round_reports_its_exit_once_with_the_launchers_state_then() {
    // Rounds from tubes 6, 3, 9 (0-based 5, 2, 8), 0.3 s apart.
    let mut p = Bm21Params::seed_000(DT_NS);
    p.order[..3].copy_from_slice(&[5, 2, 8]);
    let mut m = Bm21Model::new(p);
    let mut out = ModelOutput::default();
    let mut exits = Vec::new();
    for tick in 0..1200u64 {
        if tick % 300 == 0 && tick < 900 {
            m.fire().expect("fire");
        }
        m.step(&mut out);
        while let Some(e) = m.take_round_exit() {
            // The step ending t_c = 0.121 s after the fire: the exit is
            // at its end (sub-steps of 0.5 ms put 121 ms on a boundary),
            // and the state reported is the launcher's as the step ends.
            assert_eq!(e.offset_ns, DT_NS);
            let ls = m.exit_state(e.tube as usize - 1, 3.0);
            assert_eq!(e.elevation_rad, ls.elevation_rad);
            assert_eq!(e.traverse_rad, ls.traverse_rad);
            assert_eq!(e.pitch_rate_rad_s, ls.pitch_rate_rad_s);
            assert_eq!(e.tip_velocity_m_s, ls.tip_velocity_m_s);
            exits.push((tick, e));
        }
    }
    let seen: Vec<(u64, u32, u32)> = exits.iter().map(|(t, e)| (*t, e.round, e.tube)).collect();
    assert_eq!(seen, [(120, 1, 6), (420, 2, 3), (720, 3, 9)]);
    // The laying is the profile's; the first round leaves a launcher at
    // rest (only the rocket's own braking has moved it: well under 0.1°).
    let e = exits[0].1;
    assert_eq!(e.laid_elevation_rad, 25f64.to_radians());
    assert_eq!(e.laid_traverse_rad, 30f64.to_radians());
    assert!((e.elevation_rad - e.laid_elevation_rad).abs() < 1e-3);
    // Later rounds leave a moving launcher.
    assert!(exits[1].1.pitch_rate_rad_s.abs() > 1e-3, "{:?}", exits[1].1);
}

#[test]
fn a_reset_forgets_exits_not_taken() {
    let mut m = model();
    let mut out = ModelOutput::default();
    m.fire().expect("fire");
    for _ in 0..121 {
        m.step(&mut out);
    }
    m.reset();
    assert_eq!(m.take_round_exit(), None);
    // And a step without exits reports none.
    m.step(&mut out);
    assert_eq!(m.take_round_exit(), None);
}

#[test]
fn a_round_fired_at_another_laying_pushes_along_that_tube_and_leaves_at_it() {
    let mut p = Bm21Params::seed_000(DT_NS);
    let far = (45f64.to_radians(), 0.0);
    p.layings.push(far);
    let mut m = Bm21Model::new(p.clone());
    let mut out = ModelOutput::default();
    assert_eq!(
        m.fire_laid(2),
        Err(ModelRefusal::UnknownLaying { laying: 2 })
    );
    m.fire().expect("laying 0");
    // Not while that launch is under way…
    m.step(&mut out);
    assert_eq!(m.fire_laid(1), Err(ModelRefusal::LayingWhileFiring));
    // …but once its force has ended (t_c + T_e ≈ 0.28 s).
    let mut exits = Vec::new();
    for tick in 1..1200u64 {
        if tick == 500 {
            m.fire_laid(1).expect("re-laid between launches");
        }
        m.step(&mut out);
        while let Some(e) = m.take_round_exit() {
            exits.push(e);
        }
    }
    assert_eq!(exits.len(), 2);
    assert_eq!(
        (exits[0].laid_elevation_rad, exits[0].laid_traverse_rad),
        (p.elevation_rad, p.traverse_rad)
    );
    assert_eq!(
        (exits[1].laid_elevation_rad, exits[1].laid_traverse_rad),
        far
    );
    assert!((exits[1].elevation_rad - far.0).abs() < 1e-2);
    assert!(exits[1].traverse_rad.abs() < 1e-2);
    // Straight ahead the force has no sideways part: a round fired that
    // way sways the vehicle far less than one traversed 30° to the right.
    let mut sway = |laying: u8| {
        let mut m = Bm21Model::new(p.clone());
        m.fire_laid(laying).expect("fire");
        let mut sway: f64 = 0.0;
        for _ in 0..600 {
            m.step(&mut out);
            sway = sway.max(out.truck.position_m[1].abs());
        }
        sway
    };
    let (side, ahead) = (sway(0), sway(1));
    assert!(
        ahead < 0.25 * side,
        "sway {ahead} m ahead vs {side} m at 30°"
    );
}
