//! A 5-round burst from rest on the bundled `ags17` profile (the trigger
//! held for 5 rounds, 0.6 s of 1 ms ticks), timed: the Rust half of
//! `bench/ags17-vs-scipy.sh`, whose SciPy twin is `bench/ags17_scipy.py`.
//! Prints per round the ignition, the peak chamber pressure, the muzzle
//! velocity, the cycle to the next ignition and the body's pitch `q[4]`
//! and yaw `q[5]` as the grenade leaves, then the median wall time of one
//! run (model built, 5 fires, 600 steps) over `RUNS` runs, and the same as
//! JSON on the last line:
//! `cargo run --release -p motion-profiles --example ags17_burst [RUNS [PROFILE]]`
//! (PROFILE: the bundled `ags17` unless a path is given, e.g. a copy with
//! other sub-steps for a convergence check). With `AGS17_FEET=1` the first
//! run's gun at every tick on stderr ([`feet_trace`]; the twin's `--feet`
//! prints the same columns).

use std::time::Instant;

use motion_profiles::ModelProfile;
use motion_profiles::ags17::model::Ags17Model;
use motion_profiles::ags17::profile::Ags17Profile;
use rt_core::model::{Model, ModelOutput};

const ROUNDS: usize = 5;
const TICKS: u64 = 600;

/// One round as the model reports it at the muzzle.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Round {
    ignition_s: f64,
    exit_s: f64,
    peak_pa: f64,
    muzzle_m_s: f64,
    /// Body pitch q[4] and yaw q[5] at the exit, rad.
    pitch_rad: f64,
    yaw_rad: f64,
}

/// A stoppage: its time, s, and kind.
type Stop = Option<(f64, String)>;

/// `AGS17_FEET=1`: the gun at the tick's end on stderr: the time, s; per
/// foot its normal force n0 + f_z (N, negative: lifted), its springs'
/// horizontal pull over μ × normal (1: slipping; 0 if lifted) and its
/// anchor x, y (m); then `X` the bolt's travel (m), `XD` its velocity
/// (m/s), `P` the chamber pressure (Pa) and `q` the body's six coordinates
/// (m, rad).
fn feet_trace(m: &Ags17Model, t: f64) {
    let mount = m.gun().mount();
    let mp = mount.params();
    let g = m.state().gun.mount;
    let n0 = mount.preloads_n();
    let mut line = format!("{t:.6}");
    for (j, f) in mp.feet.iter().enumerate() {
        let r = f.at_m;
        let at = |v: &[f64; 6]| {
            [
                v[0] + v[4] * r[2] - v[5] * r[1],
                v[1] + v[5] * r[0] - v[3] * r[2],
                v[2] + v[3] * r[1] - v[4] * r[0],
            ]
        };
        let (d, dd) = (at(&g.q), at(&g.qd));
        let k = f.stiffness_n_per_m;
        let normal = n0[j] - k[2] * d[2] - f.damping_n_s_per_m[2] * dd[2];
        let a = g.anchor_m[j];
        let pull = (k[0] * (d[0] - a[0])).hypot(k[1] * (d[1] - a[1]));
        line += &format!(
            "  {:9.3} {:7.4} {:+.4e} {:+.4e}",
            normal,
            if normal > 0.0 {
                pull / (mp.friction_coefficient * normal)
            } else {
                0.0
            },
            a[0],
            a[1]
        );
    }
    let c = &m.state().gun.cycle;
    line += &format!(" X {:.6e} XD {:.6e} P {:.6e} q", c.x, c.xd, c.gas.p);
    for v in g.q {
        line += &format!(" {v:+.6e}");
    }
    eprintln!("{line}");
}

fn run(p: &Ags17Profile, trace: bool) -> (Vec<Round>, Stop) {
    let mut m = Ags17Model::new(p, p.sim.dt_ns).expect("the profile builds a model");
    for _ in 0..ROUNDS {
        m.fire().expect("the box holds the burst");
    }
    let dt = p.sim.dt_ns as f64 * 1e-9;
    let mut out = ModelOutput::default();
    let mut rounds = Vec::with_capacity(ROUNDS);
    let mut stop = None;
    for tick in 0..TICKS {
        m.step(&mut out);
        if trace {
            feet_trace(&m, (tick + 1) as f64 * dt);
        }
        while let Some(e) = m.take_round_exit() {
            let exit_s = tick as f64 * dt + e.offset_ns as f64 * 1e-9;
            rounds.push(Round {
                ignition_s: exit_s - e.time_in_bore_s,
                exit_s,
                peak_pa: e.peak_pressure_pa,
                muzzle_m_s: e.muzzle_velocity_m_s,
                // RoundExit: elevation = laid − q[4], traverse = laid − q[5].
                pitch_rad: -(e.elevation_rad - e.laid_elevation_rad),
                yaw_rad: -(e.traverse_rad - e.laid_traverse_rad),
            });
        }
        if let Some(s) = m.take_stoppage() {
            let t = tick as f64 * dt + s.offset_ns as f64 * 1e-9;
            stop = Some((t, format!("{:?} after round {}", s.kind, s.round)));
        }
    }
    (rounds, stop)
}

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .map_or(20, |a| a.parse().expect("RUNS: a whole number"))
        .max(1);
    let spec = std::env::args().nth(2).unwrap_or_else(|| "ags17".into());
    let profile = motion_profiles::load(&spec).expect("an ags17 profile");
    let ModelProfile::Ags17(p) = profile.model else {
        panic!("{spec} is not an ags17 profile")
    };
    let mut times = Vec::with_capacity(runs);
    let trace = std::env::var_os("AGS17_FEET").is_some();
    let mut first: Option<(Vec<Round>, Stop)> = None;
    for k in 0..runs {
        let t0 = Instant::now();
        let r = std::hint::black_box(run(std::hint::black_box(&p), trace && k == 0));
        times.push(t0.elapsed().as_secs_f64());
        match &first {
            None => first = Some(r),
            Some(f) => assert_eq!(f, &r, "every run gives the same burst"),
        }
    }
    let (rounds, stop) = first.unwrap_or_default();
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let dt = p.sim.dt_ns as f64 * 1e-9;
    println!(
        "launchsim ags17: {ROUNDS}-round burst from rest, {TICKS} ticks of {:.0} ms, sub-steps {}/{}/{} µs",
        dt * 1e3,
        p.integration.shot_step_us,
        p.integration.cycle_step_us,
        p.integration.rest_step_us
    );
    println!(
        "{:>5} {:>12} {:>12} {:>10} {:>10} {:>11} {:>11} {:>11}",
        "round", "ignition s", "exit s", "peak MPa", "v0 m/s", "cycle s", "pitch mrad", "yaw mrad"
    );
    let cycle = |i: usize| {
        rounds
            .get(i + 1)
            .map(|n| n.ignition_s - rounds[i].ignition_s)
    };
    let mut json = Vec::new();
    for (i, r) in rounds.iter().enumerate() {
        let c = cycle(i);
        println!(
            "{:>5} {:>12.7} {:>12.7} {:>10.4} {:>10.4} {:>11} {:>11.5} {:>11.5}",
            i + 1,
            r.ignition_s,
            r.exit_s,
            r.peak_pa * 1e-6,
            r.muzzle_m_s,
            c.map_or("-".to_string(), |c| format!("{c:.7}")),
            r.pitch_rad * 1e3,
            r.yaw_rad * 1e3
        );
        json.push(format!(
            "{{\"round\":{},\"ignition_s\":{:e},\"exit_s\":{:e},\"peak_mpa\":{:e},\"muzzle_m_s\":{:e},\"cycle_s\":{},\"pitch_mrad\":{:e},\"yaw_mrad\":{:e}}}",
            i + 1,
            r.ignition_s,
            r.exit_s,
            r.peak_pa * 1e-6,
            r.muzzle_m_s,
            c.map_or("null".to_string(), |c| format!("{c:e}")),
            r.pitch_rad * 1e3,
            r.yaw_rad * 1e3
        ));
    }
    if let Some((t, kind)) = &stop {
        println!("stoppage: {kind} at {t:.4} s (tick resolution)");
    }
    println!(
        "median wall time of one run: {:.3} ms ({runs} runs, min {:.3} ms)",
        median * 1e3,
        times[0] * 1e3
    );
    println!(
        "{{\"side\":\"rust\",\"runs\":{runs},\"median_s\":{median:e},\"min_s\":{:e},\"stoppage\":{},\"rounds\":[{}]}}",
        times[0],
        stop.map_or("null".to_string(), |(t, k)| format!("[\"{k}\",{t:e}]")),
        json.join(",")
    );
}
