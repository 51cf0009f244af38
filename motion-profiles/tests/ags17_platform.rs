//! The AGS-17's bursts through its station's platform (`hexapod-6dof-gunner`):
//! every tick within every limit and every promise of the platform's states
//! kept (the checker and the promises of the platform tests), with a burst
//! under way when the platform is parked or e-stopped.

mod common;

use common::{Checker, Promises};
use motion_profiles::ModelProfile;
use motion_profiles::ags17::model::Ags17Model;
use rt_core::cueing::{Cueing, PlatformCommand};
use rt_core::model::{Model, ModelOutput};

const DT_NS: u64 = 1_000_000;

/// A burst of `rounds` at `fire_tick` with `commands`, every tick checked;
/// the largest |heave acceleration| the platform was commanded.
fn drive(rounds: u32, fire_tick: u64, commands: &[(u64, PlatformCommand)], ticks: u64) -> f64 {
    let profile = motion_profiles::load("ags17").expect("ags17");
    let platform =
        motion_profiles::load_platform(profile.station_platform(), DT_NS).expect("platform");
    assert!(
        platform.source.contains("hexapod-6dof-gunner"),
        "{}",
        platform.source
    );
    let ModelProfile::Ags17(p) = profile.model else {
        panic!("ags17")
    };
    let mut model = Ags17Model::new(&p, DT_NS).expect("model");
    let mut c = Cueing::new(platform.config.clone(), DT_NS).expect("stage");
    let mut chk = Checker::new(&platform.config, DT_NS as f64 * 1e-9);
    let mut pr = Promises::new(&c);
    let mut out = ModelOutput::default();
    let mut peak = 0.0f64;
    let mut limited = 0;
    for k in 0..ticks {
        for (_, cmd) in commands.iter().filter(|(t, _)| *t == k) {
            pr.command(&mut c, k, *cmd).expect("promise");
        }
        if k == fire_tick {
            for _ in 0..rounds {
                model.fire().expect("fires");
            }
        }
        model.step(&mut out);
        while model.take_round_exit().is_some() {}
        let (sp, _) = c.tick(&out.truck, &out.launcher, out.shot_index, true);
        chk.check(k, &sp)
            .unwrap_or_else(|e| panic!("tick {k}: {e}"));
        pr.tick(&mut c, k)
            .unwrap_or_else(|e| panic!("tick {k}: {e}"));
        peak = peak.max(sp.acceleration_m_per_s2[2].abs());
        if k > fire_tick && c.state() == rt_core::cueing::PlatformState::Active && sp.limits != 0 {
            limited += 1;
        }
    }
    assert_eq!(out.shot_index, rounds, "the burst fired");
    // Low-passed (cueing.prefilter_hz), the cue is the filters', not the
    // gate's: no limit acts while the burst is cued.
    assert_eq!(limited, 0, "ticks the gate limited during the burst");
    peak
}

#[test]
fn a_burst_through_the_gunners_platform_keeps_every_limit_and_promise() {
    use PlatformCommand::{EStop, Engage, Park};
    // Engaged, a burst of 10: a cue, within the limits.
    let peak = drive(10, 2500, &[(0, Engage)], 5000);
    assert!(peak > 0.1, "the burst is felt: {peak} m/s²");
    // Parked and e-stopped in the middle of a burst.
    drive(10, 2500, &[(0, Engage), (2800, Park)], 9000);
    drive(
        29,
        2500,
        &[(0, Engage), (3100, EStop), (7000, Engage)],
        12000,
    );
}
