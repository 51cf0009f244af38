//! The bundled WW-4's sub-step is short enough: a salvo with it agrees
//! with one at a sub-step ten times finer on every rocket's exit (speed,
//! elevation, pitch rate, time) and on the launcher's largest swings, in
//! both thrust readings and both isolation modes, with the servo's lag.

use motion_profiles::ModelProfile;
use motion_profiles::ww4::profile::{IsolationModeName, Ww4Profile};
use rt_core::model::{Model, ModelOutput, RoundExit};

fn bundled() -> Ww4Profile {
    let ModelProfile::Ww4(p) = motion_profiles::load("ww4").expect("ww4").model else {
        panic!("not ww4")
    };
    p
}

/// A salvo of the pack from rest: the exits and the largest |heave| and
/// |guide pitch| of the frames.
fn salvo(p: &Ww4Profile) -> (Vec<RoundExit>, f64, f64) {
    let mut m = p.build(p.sim.dt_ns).expect("model");
    let mut out = ModelOutput::default();
    let (mut exits, mut heave, mut pitch) = (Vec::new(), 0.0f64, 0.0f64);
    for tick in 0..2500 {
        if tick == 100 {
            for _ in 0..p.pack.tubes_across_m.len() {
                m.fire().expect("fire");
            }
        }
        m.step(&mut out);
        exits.extend(m.take_round_exit());
        heave = heave.max(out.truck.position_m[2].abs());
        let q = out.launcher.orientation_xyzw;
        pitch = pitch.max((2.0 * q[1].atan2(q[3])).abs());
    }
    (exits, heave, pitch)
}

#[test]
fn the_profiles_sub_step_agrees_with_one_ten_times_finer() {
    let base = bundled();
    for reading in ["guide", "rocket"] {
        for mode in [IsolationModeName::Passive, IsolationModeName::Active] {
            let mut coarse = base.clone();
            coarse.rocket.thrust_reaction = reading.into();
            coarse.isolation.mode = mode;
            let mut fine = coarse.clone();
            fine.integration.step_us /= 10.0;
            let ((ea, ha, pa), (eb, hb, pb)) = (salvo(&coarse), salvo(&fine));
            let what = format!("{reading} {mode:?}");
            assert_eq!(ea.len(), 4, "{what}: {ea:?}");
            assert_eq!(ea.len(), eb.len(), "{what}");
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            for (a, b) in ea.iter().zip(&eb) {
                assert!(
                    rel(a.muzzle_velocity_m_s, b.muzzle_velocity_m_s) < 1e-4,
                    "{what}: {a:?} {b:?}"
                );
                assert!(
                    (a.time_in_bore_s - b.time_in_bore_s).abs() < 1e-6,
                    "{what}: {a:?} {b:?}"
                );
                let laid = a.laid_elevation_rad;
                assert!(
                    rel(a.elevation_rad - laid, b.elevation_rad - laid) < 5e-3,
                    "{what}: {a:?} {b:?}"
                );
                assert!(
                    rel(a.pitch_rate_rad_s, b.pitch_rate_rad_s) < 5e-3,
                    "{what}: {a:?} {b:?}"
                );
            }
            assert!(
                rel(ha, hb) < 5e-3 && rel(pa, pb) < 5e-3,
                "{what}: {ha} {hb} {pa} {pb}"
            );
            eprintln!(
                "{what}: heave {:.2e}, pitch {:.2e}, exit speed {:.2e}",
                rel(ha, hb),
                rel(pa, pb),
                rel(ea[0].muzzle_velocity_m_s, eb[0].muzzle_velocity_m_s)
            );
        }
    }
}
