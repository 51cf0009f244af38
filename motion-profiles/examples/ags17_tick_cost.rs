//! Where an AGS-17 tick's time goes: every tick of a 10-round burst from
//! rest timed, by firing phase at the tick's start (model only, no cueing):
//! `cargo run --release -p motion-profiles --example ags17_tick_cost`.

use motion_profiles::ModelProfile;
use motion_profiles::ags17::model::Ags17Model;
use rt_core::model::{Model, ModelOutput};

fn main() {
    let ModelProfile::Ags17(p) = motion_profiles::load("ags17").expect("ags17").model else {
        unreachable!("bundled ags17")
    };
    let mut m = Ags17Model::new(&p, p.sim.dt_ns).expect("model");
    let mut out = ModelOutput::default();
    let mut by_phase: Vec<Vec<f64>> = vec![Vec::new(); 5];
    for rep in 0..5 {
        m.reset();
        for _ in 0..10 {
            m.fire().expect("fire");
        }
        for _ in 0..1300 {
            let t0 = std::time::Instant::now();
            m.step(&mut out);
            let us = t0.elapsed().as_secs_f64() * 1e6;
            while m.take_round_exit().is_some() {}
            if us > 500.0 {
                let c = m.state().gun.cycle;
                eprintln!(
                    "slow {us:.0} µs: phase {} x {:.4} xd {:.3} p {:.3e} l {:.3} v {:.1} z {:.3} exited {} t {:.5} ign {:.5}",
                    out.firing_phase,
                    c.x,
                    c.xd,
                    c.gas.p,
                    c.gas.l,
                    c.gas.v,
                    c.gas.z,
                    c.gas.exited,
                    c.t,
                    c.ignited_at
                );
            }
            if rep > 0 {
                by_phase[out.firing_phase as usize].push(us);
            }
        }
    }
    for (k, v) in by_phase.iter_mut().enumerate() {
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let q = |f: f64| v[((v.len() - 1) as f64 * f) as usize];
        println!(
            "phase {k}: n={} p50={:.1}µs p99={:.1}µs max={:.1}µs",
            v.len(),
            q(0.5),
            q(0.99),
            v[v.len() - 1]
        );
    }
}
