//! The bundled AGS-17's sub-steps are short enough: a run with them agrees
//! with one ten times finer to 0.5 % on the first round's peak pressure and
//! muzzle velocity and on the cycle to the next round, on the tripod, with
//! either contact law.

use motion_profiles::ModelProfile;
use motion_profiles::ags17::calibrate::measure;

#[test]
fn the_profiles_sub_steps_agree_with_ten_times_finer_ones_within_half_a_percent() {
    let ModelProfile::Ags17(p) = motion_profiles::load("ags17").expect("ags17").model else {
        panic!("not ags17")
    };
    for contact in ["unilateral", "bilateral"] {
        let mut coarse = p.clone();
        coarse.tripod.contact = contact.into();
        let mut fine = coarse.clone();
        fine.integration.shot_step_us /= 10.0;
        fine.integration.cycle_step_us /= 10.0;
        fine.integration.rest_step_us /= 10.0;
        let (a, b) = (
            measure(&coarse).expect("fires"),
            measure(&fine).expect("fires"),
        );
        let rel = |x: f64, y: f64| (x / y - 1.0).abs();
        assert!(
            rel(a.peak_pa, b.peak_pa) < 5e-3,
            "{contact}: {a:?} vs {b:?}"
        );
        assert!(
            rel(a.muzzle_m_s, b.muzzle_m_s) < 5e-3,
            "{contact}: {a:?} vs {b:?}"
        );
        assert!(
            rel(a.cycle_s, b.cycle_s) < 5e-3,
            "{contact}: {a:?} vs {b:?}"
        );
        eprintln!(
            "{contact}: peak {:.3e}, muzzle {:.3e}, cycle {:.3e}",
            rel(a.peak_pa, b.peak_pa),
            rel(a.muzzle_m_s, b.muzzle_m_s),
            rel(a.cycle_s, b.cycle_s)
        );
    }
}
