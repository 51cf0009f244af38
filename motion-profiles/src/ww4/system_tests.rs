//! The WW-4 system's tests: launches from a standing and a moving carrier,
//! both thrust readings, passive against active mounts (seed 004's
//! qualitative claims), the named failure, convergence.

use super::*;
use crate::ww4::carrier::CarrierInput;
use crate::ww4::launcher::{MountParams, MountStops, ThrustReaction};

/// A launcher of the WW-4's class (round figures; the profile cites its
/// own).
pub(crate) fn params(thrust: ThrustReaction, mode: IsolationMode) -> Ww4Params {
    let mut across = [0.0; MAX_TUBES];
    across[..4].copy_from_slice(&[0.06, -0.06, 0.06, -0.06]);
    Ww4Params {
        launcher: LauncherParams {
            platform_kg: 350.0,
            platform_inertia_kg_m2: 40.0,
            mounts: [
                MountParams {
                    x_m: 0.5,
                    stiffness_n_per_m: 6.3e5,
                    damping_n_s_per_m: 2.5e3,
                },
                MountParams {
                    x_m: -0.5,
                    stiffness_n_per_m: 6.3e5,
                    damping_n_s_per_m: 2.5e3,
                },
            ],
            stops: MountStops {
                travel_m: 0.04,
                stiffness_n_per_m: 6.3e6,
                damping_n_s_per_m: 2.5e4,
            },
            pivot_m: [0.0, 0.4],
            guide_kg: 60.0,
            guide_inertia_kg_m2: 16.0,
            guide_cg_m: [0.2, 0.0],
            joint_stiffness_n_m_per_rad: 1.5e5,
            joint_damping_n_m_s_per_rad: 200.0,
            elevation_rad: 10f64.to_radians(),
            gravity_m_per_s2: 9.80665,
            thrust,
        },
        rocket: crate::ww4::rocket::tests::rocket(),
        servo: ServoParams {
            time_constant_s: 0.0,
            stroke_m: 0.03,
            rate_m_s: 0.5,
        },
        gains: [Gains {
            carrier: -1.0,
            platform: -2.0,
        }; 2],
        mode,
        carrier: CarrierInput::Standing,
        mounts_on_carrier_m: [-1.0, -2.0],
        carrier_fade_s: 0.0,
        rest_along_m: -0.3,
        tubes_across_m: across,
        tubes: 4,
    }
}

/// A run: one rocket fired at 0.05 s, sub-steps `h`, for `until` s; the
/// trace of (t, y, guide elevation change) and the exit.
fn launch(p: Ww4Params, h: f64, until: f64) -> (Vec<(f64, f64, f64)>, Option<Exit>, u32) {
    let sys = System::new(p).expect("stands");
    let mut s = sys.at_rest();
    let alpha0 = sys.elevation_rad(&s);
    let (mut trace, mut exit, mut all) = (Vec::new(), None, 0);
    let steps = (until / h).round() as usize;
    for k in 0..steps {
        if k == (0.05 / h).round() as usize {
            assert!(sys.ignite(&mut s));
        }
        let (e, x, used, _) = sys.step(&mut s, h);
        assert!((used - h).abs() < 1e-15, "{used}");
        all |= e;
        exit = exit.or(x);
        trace.push((s.t, s.q[Y], sys.elevation_rad(&s) - alpha0));
    }
    (trace, exit, all)
}

#[test]
fn a_rocket_is_released_leaves_the_guide_and_the_launcher_rings_down() {
    let (trace, exit, events) = launch(
        params(ThrustReaction::Rocket, IsolationMode::Passive),
        2.5e-4,
        1.5,
    );
    assert_eq!(
        events & (event::RELEASE | event::EXIT),
        event::RELEASE | event::EXIT
    );
    let x = exit.expect("left");
    // Thrust 5.8 kN on ~10 kg over 1.5 m: about 40 m/s in about 75 ms.
    assert!((35.0..45.0).contains(&x.relative_speed_m_s), "{x:?}");
    assert!((0.06..0.1).contains(&x.time_on_guide_s), "{x:?}");
    // Spin from the canted nozzles: a fraction of the burnout spin.
    assert!(x.spin_rad_s > 1.0 && x.spin_rad_s < 20.0, "{x:?}");
    // The rocket leaves nearly along the guide.
    let dir = x.velocity_m_s[1].atan2(x.velocity_m_s[0]);
    assert!((dir - x.elevation_rad).abs() < 0.01, "{dir} vs {x:?}");
    // Rings down about its new static place (the rocket's weight gone):
    // the last 0.2 s move little against the largest swing.
    let end = trace.last().expect("ran").2;
    let peak = trace.iter().map(|r| (r.2 - end).abs()).fold(0.0, f64::max);
    let tail = trace
        .iter()
        .filter(|r| r.0 > 1.3)
        .map(|r| (r.2 - end).abs())
        .fold(0.0, f64::max);
    assert!(peak > 1e-5 && tail < 0.05 * peak, "{peak} {tail}");
    assert!(end.abs() > 1e-5, "a new static angle: {end}");
}

/// The largest |heave| and |guide angle change| in [from, to), each taken
/// about the run's last value (its new static place once the rocket has
/// left: the paper's "RMS of the guide angle" is ambiguous there, this is
/// the swing about where it settles).
fn peaks(trace: &[(f64, f64, f64)], from: f64, to: f64) -> (f64, f64) {
    let end = *trace.last().expect("ran");
    let w = trace.iter().filter(|r| r.0 >= from && r.0 < to);
    w.fold((0.0, 0.0), |(y, a), r| {
        (y.max((r.1 - end.1).abs()), a.max((r.2 - end.2).abs()))
    })
}

#[test]
fn the_printed_reading_shakes_the_launcher_an_order_of_magnitude_more() {
    let run = |t| launch(params(t, IsolationMode::Passive), 2.5e-4, 0.6).0;
    let (rocket, guide) = (run(ThrustReaction::Rocket), run(ThrustReaction::Guide));
    // While the rocket is on the guide and just after.
    let (yr, ar) = peaks(&rocket, 0.05, 0.2);
    let (yg, ag) = peaks(&guide, 0.05, 0.2);
    assert!(
        yg > 5.0 * yr && ag > 5.0 * ar,
        "heave {yr} vs {yg}, guide {ar} vs {ag}"
    );
}

#[test]
fn the_active_mount_lowers_the_guide_angle_over_the_whole_run_and_the_platforms_displacement() {
    // Seed 004's claim (Figs. 9-10), in the printed reading of the thrust
    // (the paper's equations): in every 50 ms window from ignition on.
    let t = ThrustReaction::Guide;
    let passive = launch(params(t, IsolationMode::Passive), 2.5e-4, 1.5).0;
    let active = launch(params(t, IsolationMode::Active), 2.5e-4, 1.5).0;
    for k in 1..20 {
        let (from, to) = (0.05 * k as f64, 0.05 * (k + 1) as f64);
        let (yp, ap) = peaks(&passive, from, to);
        let (ya, aa) = peaks(&active, from, to);
        assert!(aa < ap, "{from}-{to} s: guide {aa} vs {ap}");
        assert!(ya < yp, "{from}-{to} s: heave {ya} vs {yp}");
    }
    // With the thrust on the rocket alone the launch excites the guide on
    // its own joint (12 Hz) more than the platform: the active mount still
    // lowers the platform's swing and the guide's largest one.
    let t = ThrustReaction::Rocket;
    let passive = launch(params(t, IsolationMode::Passive), 2.5e-4, 1.5).0;
    let active = launch(params(t, IsolationMode::Active), 2.5e-4, 1.5).0;
    let (yp, ap) = peaks(&passive, 0.05, 1.0);
    let (ya, aa) = peaks(&active, 0.05, 1.0);
    assert!(
        ya < 0.5 * yp && aa < ap,
        "heave {ya} vs {yp}, guide {aa} vs {ap}"
    );
}

#[test]
fn on_a_rocking_carrier_the_active_mounts_carrier_term_keeps_the_platform_still() {
    let rocking = |mode| {
        let mut p = params(ThrustReaction::Rocket, mode);
        p.carrier = CarrierInput::Harmonic {
            heave_m: 0.003,
            pitch_rad: 0.002,
            frequency_hz: 4.0,
            pitch_phase_rad: 0.7,
        };
        // Carrier term only: the platform term off.
        p.gains = [Gains {
            carrier: -1.0,
            platform: 0.0,
        }; 2];
        // Before the launch at 0.05 s: the carrier's motion alone.
        let t = launch(p, 2.5e-4, 0.05).0;
        t.iter().fold((0.0f64, 0.0f64), |(y, a), r| {
            (y.max(r.1.abs()), a.max(r.2.abs()))
        })
    };
    let (yp, ap) = rocking(IsolationMode::Passive);
    let (ya, aa) = rocking(IsolationMode::Active);
    assert!(yp > 1e-3, "the carrier moves the passive platform: {yp}");
    assert!(ya < 1e-6 && aa < 1e-6, "{ya} {aa} (passive {yp} {ap})");
}

#[test]
fn a_motor_too_weak_for_the_detent_leaves_its_rocket_on_the_guide_a_named_event() {
    let mut p = params(ThrustReaction::Rocket, IsolationMode::Passive);
    p.rocket.exhaust_velocity_m_s = 300.0;
    let (_, exit, events) = launch(p, 2.5e-4, 1.3);
    assert!(exit.is_none());
    assert_eq!(events & (event::STUCK | event::RELEASE), event::STUCK);
}

#[test]
fn quarter_millisecond_sub_steps_agree_with_ten_times_finer_ones() {
    let run = |h| {
        launch(
            params(ThrustReaction::Rocket, IsolationMode::Active),
            h,
            0.3,
        )
    };
    let ((ca, xa, _), (cb, xb, _)) = (run(2.5e-4), run(2.5e-5));
    let (xa, xb) = (xa.expect("left"), xb.expect("left"));
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(
        rel(xa.relative_speed_m_s, xb.relative_speed_m_s) < 1e-6,
        "{xa:?} {xb:?}"
    );
    assert!(
        (xa.time_on_guide_s - xb.time_on_guide_s).abs() < 1e-7,
        "{xa:?} {xb:?}"
    );
    assert!(
        rel(xa.pitch_rate_rad_s, xb.pitch_rate_rad_s) < 1e-3,
        "{xa:?} {xb:?}"
    );
    let (pa, pb) = (peaks(&ca, 0.0, 0.3), peaks(&cb, 0.0, 0.3));
    assert!(rel(pa.1, pb.1) < 5e-3, "{pa:?} {pb:?}");
}
