//! One launch of the bundled `ww4` profile, timed: the Rust half of
//! `bench/ww4-vs-scipy.sh`, whose SciPy twin is `bench/ww4_scipy.py`.
//! The carrier standing, the profile's isolation mode (passive) and thrust
//! reading (guide); the first rocket ignited at 0.05 s (a fire at that tick
//! boundary), the launcher followed to 1.5 s through the `Ww4Model` built
//! by `Ww4Profile::build` (its own RK4 sub-steps, the release and the exit
//! located inside them), then the rocket flown to impact with
//! `motion_profiles::flight_of`. Prints the exit (time, time on the guide,
//! speed relative to the guide and absolute, the guide's elevation and
//! pitch rate, the spin), the platform's heave `y`, the guide's angle on
//! its joint `b` and the guide's elevation change `a + b` at fixed times
//! and their peaks (largest magnitude at the 1 ms ticks, signed), the
//! flight (range, deviation, time of flight, apex) and the median wall
//! time of one run (model built, 1500 ticks, the flight) over `RUNS`
//! runs; the last line is the same as JSON:
//! `cargo run --release -p motion-profiles --example ww4_launch [RUNS [PROFILE]]`
//! (PROFILE: the bundled `ww4` unless a path is given, e.g. a copy with
//! other sub-steps for a convergence check).

use std::time::Instant;

use motion_profiles::ModelProfile;
use motion_profiles::ww4::launcher::{A, B, Y};
use motion_profiles::ww4::profile::Ww4Profile;
use rt_core::model::{Model, ModelOutput, RoundExit, RoundImpact};

/// Ticks of the run (1.5 s at the profile's 1 ms).
const END_S: f64 = 1.5;
/// The ignition, s (a tick boundary).
const IGNITION_S: f64 = 0.05;
/// Where the launcher is sampled, s (tick boundaries).
const SAMPLES_S: [f64; 4] = [0.1, 0.2, 0.5, 1.0];

/// The launcher at one instant: heave `y` (m), the guide on its joint `b`
/// and the guide's elevation change `a + b` (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Pose {
    heave_m: f64,
    guide_rad: f64,
    elevation_rad: f64,
}

/// What one run gives.
#[derive(Clone, Debug, PartialEq)]
struct Launch {
    ignition_s: f64,
    exit: Option<RoundExit>,
    impact: Option<RoundImpact>,
    samples: [Pose; SAMPLES_S.len()],
    /// The largest magnitude of each over the run, signed.
    peaks: Pose,
    /// The peaks' times, s.
    peak_at_s: [f64; 3],
    stoppage: Option<String>,
}

fn keep_peak(peak: &mut f64, at: &mut f64, v: f64, t: f64) {
    if v.abs() > peak.abs() {
        *peak = v;
        *at = t;
    }
}

fn run(p: &Ww4Profile) -> Launch {
    let mut m = p.build(p.sim.dt_ns).expect("the profile builds a model");
    let dt = p.sim.dt_ns as f64 * 1e-9;
    let ticks = (END_S / dt).round() as u64;
    let fire_at = (IGNITION_S / dt).round() as u64;
    let mut out = ModelOutput::default();
    let mut l = Launch {
        ignition_s: f64::NAN,
        exit: None,
        impact: None,
        samples: [Pose::default(); SAMPLES_S.len()],
        peaks: Pose::default(),
        peak_at_s: [0.0; 3],
        stoppage: None,
    };
    for tick in 0..ticks {
        if tick == fire_at {
            m.fire().expect("the pack is full");
        }
        m.step(&mut out);
        let s = m.state();
        if tick == fire_at {
            l.ignition_s = s.last_ignition_s;
        }
        if let Some(e) = m.take_round_exit() {
            l.exit = Some(e);
        }
        if let Some(st) = m.take_stoppage() {
            l.stoppage = Some(format!("{:?} at tick {}", st.kind, tick + 1));
        }
        let t = (tick + 1) as f64 * dt;
        let q = s.sys.q;
        let pose = Pose {
            heave_m: q[Y],
            guide_rad: q[B],
            elevation_rad: q[A] + q[B],
        };
        keep_peak(&mut l.peaks.heave_m, &mut l.peak_at_s[0], pose.heave_m, t);
        keep_peak(
            &mut l.peaks.guide_rad,
            &mut l.peak_at_s[1],
            pose.guide_rad,
            t,
        );
        keep_peak(
            &mut l.peaks.elevation_rad,
            &mut l.peak_at_s[2],
            pose.elevation_rad,
            t,
        );
        for (k, ts) in SAMPLES_S.iter().enumerate() {
            if tick + 1 == (ts / dt).round() as u64 {
                l.samples[k] = pose;
            }
        }
    }
    l
}

/// One run: the launch, then its flight; the wall times of each, s.
fn run_timed(p: &Ww4Profile, flight: &motion_profiles::RoundFlight) -> (Launch, [f64; 2]) {
    let t0 = Instant::now();
    let mut l = std::hint::black_box(run(std::hint::black_box(p)));
    let t1 = Instant::now();
    l.impact = std::hint::black_box(l.exit.as_ref().map(|e| flight(e)));
    let t2 = Instant::now();
    (l, [(t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64()])
}

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .map_or(20, |a| a.parse().expect("RUNS: a whole number"))
        .max(1);
    let spec = std::env::args().nth(2).unwrap_or_else(|| "ww4".into());
    let profile = motion_profiles::load(&spec).expect("a ww4 profile");
    let flight = motion_profiles::flight_of(&profile).expect("ww4 rockets fly");
    let ModelProfile::Ww4(p) = &profile.model else {
        panic!("{spec} is not a ww4 profile")
    };
    assert_eq!(
        p.carrier.input, "standing",
        "the twin covers the standing carrier only"
    );
    let mut times = Vec::with_capacity(runs);
    let mut parts = [Vec::with_capacity(runs), Vec::with_capacity(runs)];
    let mut first: Option<Launch> = None;
    for _ in 0..runs {
        let (r, t) = run_timed(p, &flight);
        times.push(t[0] + t[1]);
        parts[0].push(t[0]);
        parts[1].push(t[1]);
        match &first {
            None => first = Some(r),
            Some(f) => assert_eq!(f, &r, "every run gives the same launch"),
        }
    }
    let l = first.expect("one run at least");
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let [launcher_s, flight_s] = parts.map(|mut v| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    });
    let laid = p.guide.elevation_deg.to_radians();
    println!(
        "launchsim ww4: one launch, standing carrier, mode {:?}, thrust reading {}, ignition at {IGNITION_S} s, \
         {END_S} s of {:.0} ms ticks, sub-steps {} µs; flight RK4 {} ms",
        p.isolation.mode,
        p.rocket.thrust_reaction,
        p.sim.dt_ns as f64 * 1e-6,
        p.integration.step_us,
        motion_profiles::ww4::flight::STEP_S * 1e3
    );
    let mut json = vec![format!("\"ignition_s\":{:e}", l.ignition_s)];
    let mut put = |key: &str, label: &str, v: f64| {
        println!("{label:<34} {v:>16.9e}");
        json.push(format!("\"{key}\":{v:e}"));
    };
    if let Some(e) = &l.exit {
        let ee = [e.elevation_rad.cos(), e.elevation_rad.sin()];
        let v = [
            e.tip_velocity_m_s[0] + e.muzzle_velocity_m_s * ee[0],
            e.tip_velocity_m_s[2] + e.muzzle_velocity_m_s * ee[1],
        ];
        put("exit_s", "exit time s", l.ignition_s + e.time_in_bore_s);
        put("on_guide_s", "time on guide s", e.time_in_bore_s);
        put(
            "exit_speed_m_s",
            "exit speed (rel. guide) m/s",
            e.muzzle_velocity_m_s,
        );
        put(
            "exit_abs_speed_m_s",
            "exit speed (earth) m/s",
            v[0].hypot(v[1]),
        );
        put(
            "exit_elev_mrad",
            "exit elevation − laid mrad",
            (e.elevation_rad - laid) * 1e3,
        );
        put(
            "exit_pitch_rate_rad_s",
            "exit pitch rate rad/s",
            e.pitch_rate_rad_s,
        );
        put("exit_height_m", "exit height above ground m", e.height_m);
    }
    for (k, ts) in SAMPLES_S.iter().enumerate() {
        let s = l.samples[k];
        put(
            &format!("heave_mm@{ts}"),
            &format!("heave y at {ts} s mm"),
            s.heave_m * 1e3,
        );
        put(
            &format!("guide_mrad@{ts}"),
            &format!("guide b at {ts} s mrad"),
            s.guide_rad * 1e3,
        );
        put(
            &format!("elev_mrad@{ts}"),
            &format!("elevation a+b at {ts} s mrad"),
            s.elevation_rad * 1e3,
        );
    }
    put("heave_peak_mm", "heave y peak mm", l.peaks.heave_m * 1e3);
    put("heave_peak_s", "  at s", l.peak_at_s[0]);
    put(
        "guide_peak_mrad",
        "guide b peak mrad",
        l.peaks.guide_rad * 1e3,
    );
    put("guide_peak_s", "  at s", l.peak_at_s[1]);
    put(
        "elev_peak_mrad",
        "elevation a+b peak mrad",
        l.peaks.elevation_rad * 1e3,
    );
    put("elev_peak_s", "  at s", l.peak_at_s[2]);
    if let Some(i) = &l.impact {
        put("range_m", "range m", i.range_m);
        put("deviation_m", "deviation (right +) m", i.deviation_m);
        put("flight_s", "time of flight s", i.time_of_flight_s);
        put("apex_m", "apex m", i.apex_m);
    }
    if let Some(s) = &l.stoppage {
        println!("stoppage: {s}");
    }
    println!(
        "median wall time of one run: {:.3} ms ({runs} runs, min {:.3} ms; launcher {:.3} ms, flight {:.3} ms)",
        median * 1e3,
        times[0] * 1e3,
        launcher_s * 1e3,
        flight_s * 1e3
    );
    println!(
        "{{\"side\":\"rust\",\"runs\":{runs},\"median_s\":{median:e},\"min_s\":{:e},\"launcher_median_s\":{launcher_s:e},\"flight_median_s\":{flight_s:e},\"stoppage\":{},\"values\":{{{}}}}}",
        times[0],
        l.stoppage
            .map_or("null".to_string(), |s| format!("\"{s}\"")),
        json.join(",")
    );
}
