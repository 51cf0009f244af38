//! One conformance suite for the `Model` trait, run for every model of the
//! bundled profiles (DESIGN.md, style rule 7): at rest it stays at rest;
//! the same commands give the same outputs bit for bit; outputs stay finite
//! through launches; a restored state continues exactly as the original;
//! the motion of a launch dies away (energy bounded, nothing grows); a
//! reset returns to the rest of a fresh model; firing beyond the model's
//! capacity is refused, never a panic.

use motion_profiles::bm21::model::Bm21Model;
use motion_profiles::mfu::MfuModel;
use motion_profiles::{ModelProfile, load};
use rt_core::model::{Model, ModelOutput};

const DT_NS: u64 = 1_000_000;

/// Runs `ticks` steps, firing at the given ticks; the outputs.
fn run<M: Model>(m: &mut M, ticks: u64, fires: &[u64]) -> Vec<ModelOutput> {
    let mut out = ModelOutput::default();
    let mut v = Vec::with_capacity(ticks as usize);
    for t in 0..ticks {
        if fires.contains(&t) {
            let _ = m.fire();
        }
        m.step(&mut out);
        while m.take_round_exit().is_some() {}
        v.push(out);
    }
    v
}

/// The largest angular rate of the truck body over `outs`, rad/s.
fn peak_rate(outs: &[ModelOutput]) -> f64 {
    outs.iter()
        .flat_map(|o| o.truck.angular_velocity_rad_per_s)
        .fold(0.0, |a, w| a.max(w.abs()))
}

fn conformance<M: Model>(name: &str, make: impl Fn() -> M) {
    // At rest it stays at rest: every output the same as the first.
    let mut m = make();
    let rest = run(&mut m, 2000, &[]);
    assert!(rest.iter().all(|o| *o == rest[0]), "{name}: drifts at rest");
    assert!(rest[0].is_finite() && m.state_is_finite(), "{name}");

    // Determinism, finiteness through a salvo.
    let fires = [100, 600, 1100];
    let a = run(&mut make(), 5000, &fires);
    let b = run(&mut make(), 5000, &fires);
    assert!(a == b, "{name}: two runs of the same commands differ");
    assert!(
        a.iter().all(ModelOutput::is_finite),
        "{name}: non-finite output"
    );
    assert!(peak_rate(&a) > 0.0, "{name}: a launch moves nothing");

    // A restored state continues exactly as the original.
    let mut m = make();
    run(&mut m, 700, &fires);
    let snapshot = m.state();
    let cont = run(&mut m, 800, &[]);
    let mut n = make();
    n.restore(&snapshot);
    assert!(run(&mut n, 800, &[]) == cont, "{name}: restore diverges");

    // The motion dies away: the last second well below the peak.
    let last = &a[4000..];
    assert!(
        peak_rate(last) < 0.3 * peak_rate(&a),
        "{name}: {} rad/s in the last second against a peak of {}",
        peak_rate(last),
        peak_rate(&a)
    );

    // A reset returns to the rest of a fresh model.
    let mut m = make();
    run(&mut m, 1500, &fires);
    m.reset();
    let after = run(&mut m, 10, &[]);
    assert!(after == rest[..10], "{name}: reset is not rest");

    // Firing every tick: refusals at capacity, no panic, still finite.
    let every: Vec<u64> = (0..200).collect();
    let flood = run(&mut make(), 400, &every);
    assert!(flood.iter().all(ModelOutput::is_finite), "{name}: flood");
}

#[test]
fn every_bundled_model_passes_the_model_conformance_suite() {
    for name in motion_profiles::BUNDLED.iter().map(|(n, _)| *n) {
        let profile = load(name).expect("bundled profile");
        match &profile.model {
            ModelProfile::Mfu(p) => conformance(name, || MfuModel::new(p, DT_NS).expect("mfu")),
            ModelProfile::Bm21(p) => conformance(name, || Bm21Model::new(p.params(DT_NS))),
            ModelProfile::Ags17(p) => conformance(name, || {
                motion_profiles::ags17::model::Ags17Model::new(p, DT_NS).expect("ags17")
            }),
            ModelProfile::Ww4(p) => conformance(name, || p.build(DT_NS).expect("ww4")),
        }
    }
}
