//! The platform's state-machine fuzzer. Each case is a seed: a random
//! platform profile the loader accepts (the bundled one with up to 14 keys
//! changed by factors up to 1000 either way, a random tick rate, and half
//! the time `park_time_s` cut to exactly the bound the loader computed),
//! random vehicle motion (steps, NaN, ±1e300, noise, sines, rest, held
//! tilts), now and then with every position limit scaled up together (the
//! box coupled to the stroke: the strokes bind in every direction), and random
//! commands at random ticks (engage, park, e-stop, and each of them repeated
//! every tick), ending with an e-stop and, input allowing, an engage and a
//! park. Every tick, every DOF and actuator limit holds, the lengths inside
//! the usable stroke (the end-stop cushion is a limit; `common::Checker`)
//! and every promise of the states is kept (`common::Promises`): every park
//! and e-stop parks within `park_time_s` and within its own bound, an
//! e-stop never moves an axis away from park beyond its stopping reach, a
//! descent only ever approaches park, the platform never goes below park,
//! and parked is the park pose at rest. The gate never has to count an
//! unproven step and never refuses a step of the engage.
//!
//! `LAUNCHSIM_FUZZ_PLATFORM` the bundled platform varied (default
//! hexapod-6dof); `LAUNCHSIM_FUZZ_CASES` (default 24) or `LAUNCHSIM_FUZZ_SECONDS` sets how
//! many cases run (`scripts/fuzz-platform` runs it for longer and prints the
//! figures); `LAUNCHSIM_FUZZ_SEED` the first seed. A failure prints its
//! seed: add it to [`REGRESSIONS`].

mod common;

use common::{Checker, Promises, Rng, Worst};
use motion_profiles::platform::platform_from_text;
use motion_profiles::{BUNDLED_PLATFORMS, DEFAULT_PLATFORM};
use rt_core::cueing::{
    Cueing, OutputCause, OutputChange, OutputHealth, PlatformCommand, PlatformState,
};
use rt_core::frame::BodyKinematics;

/// Seeds of failures found, run first in every run: 22603 (an e-stop's
/// stopping motion beyond the checker's first, too tight bound: it now
/// takes the span the gate certified), 22780 (a descent's path coordinate
/// rounded past its end and moved an axis 8e-22 m beyond park: the plan
/// now never moves back or past its end).
/// Each with the generator it was found with.
const REGRESSIONS: &[(u64, Gen)] = &[(22603, Gen::V1), (22780, Gen::V1)];

/// The generator's versions: a seed names a case only with its version.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Gen {
    /// Sessions 5-15: no coupled boxes, no held tilts.
    V1,
    /// Issue 29: coupled boxes and held tilts too.
    V2,
}

/// The bundled platform the cases vary: `LAUNCHSIM_FUZZ_PLATFORM` names
/// it (default: the default platform).
fn bundled() -> toml::Table {
    let name = std::env::var("LAUNCHSIM_FUZZ_PLATFORM").unwrap_or(DEFAULT_PLATFORM.into());
    let text = BUNDLED_PLATFORMS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("LAUNCHSIM_FUZZ_PLATFORM={name}: no such bundled platform"))
        .1;
    toml::from_str(text).expect("bundled parses")
}

/// The numeric keys a case may change, as `table.sub.key`.
fn keys() -> Vec<String> {
    let mut k = Vec::new();
    for ax in ["surge", "sway", "heave"] {
        for f in [
            "min_m",
            "max_m",
            "velocity_m_s",
            "acceleration_m_s2",
            "jerk_m_s3",
        ] {
            k.push(format!("limits.{ax}.{f}"));
        }
    }
    for ax in ["roll", "pitch", "yaw"] {
        for f in [
            "min_deg",
            "max_deg",
            "velocity_deg_s",
            "acceleration_deg_s2",
            "jerk_deg_s3",
        ] {
            k.push(format!("limits.{ax}.{f}"));
        }
    }
    for f in [
        "velocity_m_s",
        "acceleration_m_s2",
        "jerk_m_s3",
        "stroke_margin_m",
    ] {
        k.push(format!("actuators.{f}"));
    }
    for f in ["park_heave_m", "park_time_s", "ramp_s", "watchdog_s"] {
        k.push(format!("safety.{f}"));
    }
    k.push("gate.bandwidth_rad_s".into());
    for f in ["onset_s", "input_limit_m_s2", "input_limit_deg_s2"] {
        k.push(format!("cueing.{f}"));
    }
    for ax in ["surge", "sway", "heave", "roll", "pitch", "yaw"] {
        for f in ["scale", "omega_rad_s", "zeta"] {
            k.push(format!("washout.{ax}.{f}"));
        }
    }
    for f in [
        "scale",
        "omega_rad_s",
        "zeta",
        "rate_limit_deg_s",
        "max_deg",
    ] {
        k.push(format!("tilt.{f}"));
    }
    k
}

fn value_mut<'a>(t: &'a mut toml::Table, key: &str) -> Option<&'a mut toml::Value> {
    let mut parts = key.split('.');
    let first = parts.next()?;
    let mut v = t.get_mut(first)?;
    for p in parts {
        v = v.as_table_mut()?.get_mut(p)?;
    }
    Some(v)
}

/// Multiplies the number at `key` by `f` (nothing if it is not there).
fn scale(t: &mut toml::Table, key: &str, f: f64) {
    if let Some(v) = value_mut(t, key)
        && let Some(x) = v.as_float().or(v.as_integer().map(|i| i as f64))
    {
        *v = toml::Value::Float(x * f);
    }
}

/// A random profile text and tick for seed `rng`.
fn random_profile(rng: &mut Rng, keys: &[String], generator: Gen) -> (String, u64) {
    let mut t = bundled();
    let n = rng.below(15);
    for _ in 0..n {
        let key = &keys[rng.below(keys.len() as u64) as usize];
        let Some(v) = value_mut(&mut t, key) else {
            continue;
        };
        let Some(x) = v.as_float().or(v.as_integer().map(|i| i as f64)) else {
            continue;
        };
        let f = if rng.chance(0.8) {
            rng.log(0.1, 10.0)
        } else {
            rng.log(1e-3, 1e3)
        };
        let f = if rng.chance(0.02) { -f } else { f };
        *v = toml::Value::Float(x * f);
    }
    // Coupled boxes (issue 29): every position limit scaled by one factor,
    // so that the DOF box's corners reach past the stroke and the strokes,
    // not the DOF limits, bound the motion in every direction at once.
    if generator == Gen::V2 && rng.chance(0.3) {
        let f = rng.log(1.0, 4.0);
        for ax in ["surge", "sway", "heave"] {
            for end in ["min_m", "max_m"] {
                scale(&mut t, &format!("limits.{ax}.{end}"), f);
            }
        }
        for ax in ["roll", "pitch", "yaw"] {
            for end in ["min_deg", "max_deg"] {
                scale(&mut t, &format!("limits.{ax}.{end}"), f);
            }
        }
        // The tilt may then use the wider rotations.
        scale(&mut t, "tilt.max_deg", f.min(2.0));
    }
    // The cueing source and the translational orders.
    let cueing = value_mut(&mut t, "cueing").and_then(|v| v.as_table_mut());
    if let Some(c) = cueing {
        match rng.below(4) {
            0 => {
                c.insert("source".into(), "launcher".into());
            }
            1 => {
                c.insert("source".into(), "blend".into());
                c.insert("launcher_weight".into(), rng.unit().into());
            }
            _ => {}
        }
    }
    for ax in ["surge", "sway", "heave"] {
        if rng.chance(0.2)
            && let Some(v) = value_mut(&mut t, &format!("washout.{ax}.order"))
        {
            *v = toml::Value::Integer(2);
        }
    }
    if rng.chance(0.4) {
        // A generous park time, so that more profiles are accepted (and
        // then, maybe, cut to the bound).
        if let Some(v) = value_mut(&mut t, "safety.park_time_s") {
            *v = toml::Value::Float(60.0);
        }
    }
    let rate = [250u64, 500, 1000, 1000, 1000, 2000][rng.below(6) as usize];
    (
        toml::to_string(&t).expect("serialises"),
        1_000_000_000 / rate,
    )
}

#[derive(Clone, Copy, Debug)]
enum Motion {
    Rest,
    Step([f64; 6]),
    Huge(f64),
    NaN,
    Noise(f64),
    Sine([f64; 6], f64),
    /// A held specific force across and along (up to 1.5 g) with a slow
    /// rotation: the tilt coordination holds the platform tilted, so that
    /// the parks and e-stops that follow start from a tilted pose.
    Tilt([f64; 6]),
}

fn random_motion(rng: &mut Rng, generator: Gen) -> Motion {
    let six = |rng: &mut Rng, a: f64| std::array::from_fn(|_| rng.range(-a, a));
    match rng.below(if generator == Gen::V2 { 10 } else { 8 }) {
        0 => Motion::Rest,
        1 | 2 => {
            let a = rng.log(0.01, 200.0);
            Motion::Step(six(rng, a))
        }
        3 => Motion::Huge([1e6, 1e30, 1e300, f64::MAX, -1e300][rng.below(5) as usize]),
        4 => Motion::NaN,
        5 => Motion::Noise(rng.log(0.1, 500.0)),
        8 | 9 => {
            let g = 9.80665;
            Motion::Tilt([
                rng.range(-1.5 * g, 1.5 * g),
                rng.range(-1.5 * g, 1.5 * g),
                rng.range(-0.3 * g, 0.3 * g),
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
            ])
        }
        _ => {
            let a = rng.log(0.1, 200.0);
            Motion::Sine(six(rng, a), rng.log(0.05, 80.0))
        }
    }
}

fn body(m: &Motion, t: f64, rng: &mut Rng) -> BodyKinematics {
    let v: [f64; 6] = match m {
        Motion::Rest => [0.0; 6],
        Motion::Step(a) | Motion::Tilt(a) => *a,
        Motion::Huge(x) => common::huge(*x),
        Motion::NaN => common::NOT_FINITE,
        Motion::Noise(a) => std::array::from_fn(|_| rng.range(-*a, *a)),
        Motion::Sine(a, f) => {
            let s = (2.0 * std::f64::consts::PI * f * t).sin();
            a.map(|x| x * s)
        }
    };
    common::kinematics(&v)
}

/// What one case did.
#[derive(Default)]
struct Outcome {
    accepted: bool,
    ticks: u64,
    parks: u64,
    tilted: u64,
    worst: Worst,
}

/// One case: `Err` with what broke.
fn case(seed: u64, keys: &[String], generator: Gen) -> Result<Outcome, String> {
    let mut rng = Rng::new(seed);
    let (text, dt_ns) = random_profile(&mut rng, keys, generator);
    let mut p = match platform_from_text("fuzz.toml", &text, dt_ns) {
        Ok(p) => p,
        Err(e) => {
            if std::env::var("LAUNCHSIM_FUZZ_VERBOSE").is_ok() {
                eprintln!("REFUSED {e}");
            }
            return Ok(Outcome::default());
        }
    };
    let dt = dt_ns as f64 * 1e-9;
    if rng.chance(0.5) {
        // The tightest park time the loader accepts.
        let b = p.config.validate(dt).map_err(|e| e.to_string())?;
        let need = (b.park_s().max(b.estop_s()) * 1e3).ceil() / 1e3;
        p.config.park_time_s = need;
        p.config
            .validate(dt)
            .map_err(|e| format!("the bound itself is refused: {e}"))?;
    }
    let cfg = p.config;
    let mut c = Cueing::new(cfg.clone(), dt_ns).map_err(|e| e.to_string())?;
    let mut chk = Checker::new(&cfg, dt);
    let mut pr = Promises::new(&c);
    let mut k = 0u64;
    let mut shots = 0u32;
    let per_s = 1.0 / dt;
    let run = |c: &mut Cueing,
               pr: &mut Promises,
               chk: &mut Checker,
               k: &mut u64,
               m: &Motion,
               valid: bool,
               shots: u32,
               rng: &mut Rng|
     -> Result<(), String> {
        let b = body(m, *k as f64 * dt, rng);
        let (sp, _) = c.tick(&b, &b, shots, valid);
        chk.check(*k, &sp)?;
        pr.tick(c, *k)?;
        *k += 1;
        Ok(())
    };
    let commands = [
        PlatformCommand::Engage,
        PlatformCommand::Park,
        PlatformCommand::EStop,
    ];
    for _ in 0..1 + rng.below(16) {
        let m = random_motion(&mut rng, generator);
        // A tilt is held long enough for the tilt coordination to reach it.
        let longest = if matches!(m, Motion::Tilt(_)) {
            8.0
        } else {
            3.0
        };
        let ticks = ((rng.log(0.001, longest) * per_s) as u64).max(1);
        let valid = rng.chance(0.95);
        let (cmd, every_tick) = match rng.below(10) {
            0..=2 => (None, false),
            3..=4 => (Some(commands[0]), false),
            5 => (Some(commands[1]), false),
            6 => (Some(commands[2]), false),
            _ => (Some(commands[rng.below(3) as usize]), true),
        };
        if rng.chance(0.5) {
            shots += 1; // a "launch": the onset window
        }
        // An output's controller (issue 18): now and then it faults (an
        // e-stop, engage held back) or reports waiting, and later ready.
        let report = match rng.below(12) {
            0 => Some(OutputHealth::Fault),
            1 => Some(OutputHealth::Waiting),
            2..=4 => Some(OutputHealth::Ready),
            _ => None,
        };
        if let Some(health) = report {
            let change = OutputChange {
                output: rng.below(3) as u8,
                health,
                cause: OutputCause::Silent,
            };
            pr.output(&mut c, k, change)?;
        }
        for t in 0..ticks {
            if let Some(cmd) = cmd
                && (t == 0 || every_tick)
            {
                pr.command(&mut c, k, cmd)?;
            }
            run(
                &mut c, &mut pr, &mut chk, &mut k, &m, valid, shots, &mut rng,
            )?;
        }
    }
    // An e-stop with the motion going on, then (valid input) engage and park.
    let m = random_motion(&mut rng, generator);
    let limit = (cfg.park_time_s * per_s).ceil() as u64 + 2;
    pr.command(&mut c, k, PlatformCommand::EStop)?;
    for _ in 0..limit {
        run(&mut c, &mut pr, &mut chk, &mut k, &m, true, shots, &mut rng)?;
    }
    if c.state() != PlatformState::Parked {
        return Err(format!("not parked {limit} ticks after the final e-stop"));
    }
    let m = match m {
        Motion::NaN | Motion::Huge(_) => Motion::Rest,
        m => m,
    };
    run(&mut c, &mut pr, &mut chk, &mut k, &m, true, shots, &mut rng)?;
    for output in 0..3 {
        let ready = OutputChange {
            output,
            health: OutputHealth::Ready,
            cause: OutputCause::Healthy,
        };
        pr.output(&mut c, k, ready)?;
    }
    pr.command(&mut c, k, PlatformCommand::Engage)?;
    let engage = c.bounds().engage_ticks() + 2;
    for _ in 0..engage {
        run(&mut c, &mut pr, &mut chk, &mut k, &m, true, shots, &mut rng)?;
    }
    if c.state() != PlatformState::Active {
        return Err(format!(
            "not active {engage} ticks after engage: {:?}",
            c.state()
        ));
    }
    for _ in 0..rng.below(3 * per_s as u64) {
        run(&mut c, &mut pr, &mut chk, &mut k, &m, true, shots, &mut rng)?;
    }
    pr.command(&mut c, k, PlatformCommand::Park)?;
    for _ in 0..limit {
        run(&mut c, &mut pr, &mut chk, &mut k, &m, true, shots, &mut rng)?;
    }
    if c.state() != PlatformState::Parked {
        return Err(format!("not parked {limit} ticks after the final park"));
    }
    let s = c.stats();
    if s.unproven != 0 || s.plan_refusals != 0 {
        return Err(format!(
            "unproven steps {} refused engage steps {}",
            s.unproven, s.plan_refusals
        ));
    }
    let mut worst = chk.worst;
    worst.merge(&pr.worst);
    Ok(Outcome {
        accepted: true,
        ticks: k,
        parks: pr.completed,
        tilted: pr.tilted_descents,
        worst,
    })
}

#[test]
fn every_accepted_profile_keeps_every_limit_and_every_promise_of_its_states() {
    let keys = keys();
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<u64>().ok());
    let cases = env("LAUNCHSIM_FUZZ_CASES").unwrap_or(24);
    let seconds = env("LAUNCHSIM_FUZZ_SECONDS");
    let first = env("LAUNCHSIM_FUZZ_SEED").unwrap_or(1);
    let started = std::time::Instant::now();
    let (mut n, mut accepted, mut ticks, mut parks, mut tilted) = (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut worst = Worst::default();
    let mut failures = Vec::new();
    let seeds = REGRESSIONS
        .iter()
        .copied()
        .chain((first..).map(|s| (s, Gen::V2)));
    for (seed, generator) in seeds {
        let done = match seconds {
            Some(s) => started.elapsed().as_secs() >= s,
            None => n >= cases + REGRESSIONS.len() as u64,
        };
        if done {
            break;
        }
        n += 1;
        match case(seed, &keys, generator) {
            Ok(o) => {
                if o.accepted {
                    accepted += 1;
                    ticks += o.ticks;
                    parks += o.parks;
                    tilted += o.tilted;
                    worst.merge(&o.worst);
                }
            }
            Err(e) => {
                eprintln!("FUZZ FAILURE seed {seed}: {e}");
                failures.push(seed);
            }
        }
    }
    let secs = started.elapsed().as_secs_f64();
    println!(
        "FUZZ cases {n} accepted {accepted} ticks {ticks} parks {parks} (descents from a tilt > 1°: {tilted}) in {secs:.1} s: {:.0} cases/min, {:.0} ticks/min",
        accepted as f64 * 60.0 / secs,
        ticks as f64 * 60.0 / secs
    );
    println!("FUZZ worst {}", worst.line());
    assert!(
        failures.is_empty(),
        "failing seeds (add them to REGRESSIONS): {failures:?}"
    );
    assert!(accepted > 0, "no case was accepted");
}
