//! The bundled `ags17` profile is calibrated (charge, burning impulse,
//! groove area) to seed 003's computed figures; this test pins it to the
//! fit: its measured burst reproduces them, and a fit started from it does
//! not move (`cargo run --release -p motion-profiles --example
//! ags17_calibrate` recomputes the values).

use motion_profiles::ModelProfile;
use motion_profiles::ags17::calibrate::{PAPER_COMPUTED, fit, measure, unknowns};

#[test]
fn the_bundled_profile_reproduces_the_papers_computed_figures() {
    let ModelProfile::Ags17(p) = motion_profiles::load("ags17").expect("ags17").model else {
        panic!("not an ags17 profile")
    };
    let s = measure(&p).expect("a burst of two fires");
    let (pk, v, t) = PAPER_COMPUTED;
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(s.peak_pa, pk) < 1e-3, "peak {} MPa", s.peak_pa / 1e6);
    assert!(rel(s.muzzle_m_s, v) < 1e-3, "muzzle {} m/s", s.muzzle_m_s);
    assert!(rel(s.cycle_s, t) < 1e-3, "cycle {} s", s.cycle_s);
    // A fit started from the profile stays there (to the profile's five
    // digits).
    let (u, err) = fit(&p, PAPER_COMPUTED).expect("fits");
    assert!(err < 1e-4, "{err}");
    for (a, b) in u.iter().zip(unknowns(&p)) {
        assert!((a / b - 1.0).abs() < 2e-4, "{u:?} from {:?}", unknowns(&p));
    }
    // A different charge misses them: the figures depend on the fit.
    let mut q = p.clone();
    q.round.charge_kg *= 1.05;
    let s = measure(&q).expect("fires");
    assert!(
        rel(s.peak_pa, pk) > 0.03 && rel(s.muzzle_m_s, v) > 0.01,
        "{s:?}"
    );
}
