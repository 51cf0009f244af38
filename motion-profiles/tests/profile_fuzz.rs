//! The profile fuzzer (issue 29): for every key of every bundled profile
//! (the four models' and the platforms', from their key tables,
//! `motion_profiles::keys`) it tries NaN, ±inf, 0, a negative value, 10⁶×
//! and 10⁻⁶× the value, the wrong type, the key missing and the key given
//! twice (and for a choice or a text, an unknown name and an empty one).
//! Each case must end one of two ways:
//! - refused, naming the file and the key as written (a range refusal also
//!   gives the value with the key's unit), and never by a panic or a hang
//!   (each load runs on a thread of its own with a watchdog; how long the
//!   loads take is measured by `scripts/fuzz-profiles`, not asserted);
//! - accepted, and then: a model's profile is built and run offline with a
//!   launch, every frame finite and without a fault, at rest before the
//!   launch, and its motion settles after it or does not for a reason its
//!   linearised modes give (a mode too slow for the run's time); a
//!   platform's runs an engage, hostile motion, a park and an e-stop
//!   through the platform checker (every limit, the usable stroke, every
//!   promise of its states, `common::Checker` and `common::Promises`).
//!
//! Every listed case runs in the test command (about 3 500, some 20 s);
//! `LAUNCHSIM_FUZZ_PROFILE_CASES=N` draws N of them at random
//! (`LAUNCHSIM_FUZZ_SEED`, default 1), and `LAUNCHSIM_FUZZ_PROFILE_SECONDS`
//! adds random cases for that long after them — several keys of a file at
//! once, scaled by up to 10^±8 (`scripts/fuzz-profiles`, which prints the
//! figures).

mod common;

use std::time::{Duration, Instant};

use common::{Checker, Promises, Rng};
use motion_profiles::keys::{Key, Kind, lookup, number};
use motion_profiles::{BUNDLED, BUNDLED_PLATFORMS, ModelVisitor};
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::cueing::{Cueing, PlatformCommand, PlatformState};
use rt_core::executive::Executive;
use rt_core::frame::flags;
use rt_core::settle::{Settling, Verdict, Why};
use rt_core::{Model, MotionFrame};

/// A mutation of one key.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mutation {
    NaN,
    Inf,
    NegInf,
    Zero,
    Negative,
    Huge,
    Tiny,
    WrongType,
    Missing,
    Duplicated,
    UnknownName,
    Empty,
    /// The value times this (the random cases of `scripts/fuzz-profiles`).
    Scale(f64),
}

const NUMERIC: [Mutation; 10] = [
    Mutation::NaN,
    Mutation::Inf,
    Mutation::NegInf,
    Mutation::Zero,
    Mutation::Negative,
    Mutation::Huge,
    Mutation::Tiny,
    Mutation::WrongType,
    Mutation::Missing,
    Mutation::Duplicated,
];

const NAMED: [Mutation; 5] = [
    Mutation::WrongType,
    Mutation::Missing,
    Mutation::Duplicated,
    Mutation::UnknownName,
    Mutation::Empty,
];

/// One case: a bundled file and its edits, a key and a mutation each.
#[derive(Clone, Debug)]
struct Case {
    file: &'static str,
    text: &'static str,
    platform: bool,
    edits: Vec<(Key, Mutation)>,
}

impl Case {
    fn name(&self) -> String {
        let e: Vec<String> = self
            .edits
            .iter()
            .map(|(k, m)| format!("`{}` {m:?}", k.path))
            .collect();
        format!("{} {}", self.file, e.join(", "))
    }
}

fn all_cases() -> Vec<Case> {
    let mut v = Vec::new();
    let mut add = |file: &'static str, text: &'static str, platform: bool, keys: &[Key]| {
        let t: toml::Table = toml::from_str(text).expect("bundled parses");
        for k in keys {
            if lookup(&t, k.path).is_none() {
                continue; // an optional key the file leaves out
            }
            let muts: &[Mutation] = match k.kind {
                Kind::Choice(_) | Kind::Text { .. } => &NAMED,
                _ => &NUMERIC,
            };
            for m in muts {
                v.push(Case {
                    file,
                    text,
                    platform,
                    edits: vec![(*k, *m)],
                });
            }
        }
    };
    for (name, text) in BUNDLED {
        let t: toml::Table = toml::from_str(text).expect("parses");
        let model = t["model"].as_str().expect("model");
        add(
            name,
            text,
            false,
            motion_profiles::profile::model_keys(model).expect("table"),
        );
    }
    for (name, text) in BUNDLED_PLATFORMS {
        add(name, text, true, motion_profiles::platform_keys::keys());
    }
    v
}

/// The value a mutation puts in place of `v`.
fn mutated(v: &toml::Value, m: Mutation) -> toml::Value {
    use toml::Value as V;
    let scaled = |f: f64| match v {
        V::Integer(i) => {
            let x = *i as f64 * f;
            if x.abs() < 9e18 && x.fract() == 0.0 {
                V::Integer(x as i64)
            } else {
                V::Float(x)
            }
        }
        _ => V::Float(number(v).unwrap_or(1.0) * f),
    };
    match m {
        Mutation::NaN => V::Float(f64::NAN),
        Mutation::Inf => V::Float(f64::INFINITY),
        Mutation::NegInf => V::Float(f64::NEG_INFINITY),
        Mutation::Zero => match v {
            V::Integer(_) => V::Integer(0),
            _ => V::Float(0.0),
        },
        Mutation::Negative => {
            let x = number(v).unwrap_or(1.0);
            let x = if x == 0.0 { -1.0 } else { -x.abs() };
            match v {
                V::Integer(_) => V::Integer(x as i64),
                _ => V::Float(x),
            }
        }
        Mutation::Huge => scaled(1e6),
        Mutation::Tiny => scaled(1e-6),
        Mutation::Scale(f) => scaled(f),
        Mutation::WrongType => match v {
            V::String(_) => V::Integer(1),
            _ => V::String("x".into()),
        },
        Mutation::UnknownName => V::String("no-such-name".into()),
        Mutation::Empty => V::String(String::new()),
        Mutation::Missing | Mutation::Duplicated => v.clone(),
    }
}

/// The case's file text.
fn case_text(c: &Case) -> String {
    let mut text = c.text.to_string();
    // A duplicated key last (the text no longer parses as a table after).
    let dup = |m: &Mutation| *m == Mutation::Duplicated;
    for (key, mutation) in c.edits.iter().filter(|(_, m)| !dup(m)) {
        text = edited(&text, key, *mutation);
    }
    if let Some((key, m)) = c.edits.iter().find(|(_, m)| dup(m)) {
        text = edited(&text, key, *m);
    }
    text
}

/// `text` with `key` mutated.
fn edited(text: &str, key: &Key, mutation: Mutation) -> String {
    let mut t: toml::Table = toml::from_str(text).expect("parses");
    let (parent, leaf) = key.path.rsplit_once('.').unwrap_or(("", key.path));
    let table = if parent.is_empty() {
        &mut t
    } else {
        let mut cur = &mut t;
        for p in parent.split('.') {
            cur = cur
                .get_mut(p)
                .and_then(|v| v.as_table_mut())
                .expect("table");
        }
        cur
    };
    let Some(old) = table.get(leaf).cloned() else {
        return text.to_string(); // removed by an earlier edit
    };
    match mutation {
        Mutation::Missing => {
            table.remove(leaf);
        }
        Mutation::Duplicated => {}
        m => {
            // Arrays: the first element (the first coordinate of a point).
            let new = match (&old, key.kind) {
                (toml::Value::Array(a), Kind::Vectors { .. }) => {
                    let mut a = a.clone();
                    if let Some(toml::Value::Array(p)) = a.first_mut() {
                        p[0] = mutated(&p[0], m);
                    }
                    toml::Value::Array(a)
                }
                (toml::Value::Array(a), _) if m != Mutation::WrongType => {
                    let mut a = a.clone();
                    a[0] = mutated(&a[0], m);
                    toml::Value::Array(a)
                }
                _ => mutated(&old, m),
            };
            table.insert(leaf.to_string(), new);
        }
    }
    let text = toml::to_string(&t).expect("serialises");
    if mutation != Mutation::Duplicated {
        return text;
    }
    // The same `leaf = …` line twice under its table's header.
    let header = if parent.is_empty() {
        None
    } else {
        Some(format!("[{parent}]"))
    };
    let mut out = String::new();
    let mut inside = header.is_none();
    let mut done = false;
    for line in text.lines() {
        if line.starts_with('[') {
            inside = header.as_deref() == Some(line.trim());
        }
        out.push_str(line);
        out.push('\n');
        if inside && !done && line.starts_with(&format!("{leaf} =")) {
            out.push_str(line);
            out.push('\n');
            done = true;
        }
    }
    assert!(done, "{}: no line for `{leaf}` to duplicate", key.path);
    out
}

/// What a case came to.
#[derive(Debug, Default)]
struct Outcome {
    refused: bool,
    accepted: bool,
    ticks: u64,
    load: Duration,
    not_settled: bool,
}

const FILE: &str = "fuzz.toml";

/// Loads `text` (a model's profile or a platform's) on a thread of its
/// own: a hang is a failure after the watchdog, not a stuck test.
fn load(text: String, platform: bool) -> Result<(Duration, Result<Loaded, String>), String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let t0 = Instant::now();
        let r = if platform {
            motion_profiles::platform::platform_from_text(FILE, &text, 1_000_000)
                .map(|p| Loaded::Platform(Box::new(p)))
                .map_err(|e| e.to_string())
        } else {
            motion_profiles::profile::from_text(FILE, &text)
                .map(|p| Loaded::Model(Box::new(p)))
                .map_err(|e| e.to_string())
        };
        let _ = tx.send((t0.elapsed(), r));
    });
    rx.recv_timeout(Duration::from_secs(30))
        .map_err(|_| "the loader did not return within 30 s (a hang)".to_string())
}

enum Loaded {
    Model(Box<motion_profiles::Profile>),
    Platform(Box<motion_profiles::PlatformProfile>),
}

fn case(c: &Case) -> Result<Outcome, String> {
    let text = case_text(c);
    let (took, r) = load(text, c.platform)?;
    let mut o = Outcome {
        load: took,
        ..Outcome::default()
    };
    match r {
        Err(e) => {
            o.refused = true;
            check_refusal(c, &e)?;
        }
        Ok(Loaded::Model(p)) => {
            o.accepted = true;
            (o.ticks, o.not_settled) = run_model(&p)?;
        }
        Ok(Loaded::Platform(p)) => {
            o.accepted = true;
            o.ticks = run_platform(&p)?;
        }
    }
    Ok(o)
}

fn check_refusal(c: &Case, e: &str) -> Result<(), String> {
    if e.contains("panicked") || !e.contains(FILE) {
        return Err(format!("the refusal does not name the file: {e}"));
    }
    // The key as written (a relation may name the other key it involves:
    // then the key is in its reason); with several edits, one of them.
    let named = c.edits.iter().find(|(k, _)| {
        let leaf = k.path.rsplit('.').next().unwrap_or(k.path);
        e.contains(leaf)
    });
    let Some((key, _)) = named else {
        // Several keys at once (the random cases) may break a relation
        // between other keys: then it names those, with their values.
        if c.edits.len() > 1 || matches!(c.edits[0].1, Mutation::Scale(_)) {
            return if e.contains('`') {
                Ok(())
            } else {
                Err(format!("the refusal names no key: {e}"))
            };
        }
        return Err(format!("the refusal names none of the keys edited: {e}"));
    };
    // A range refusal gives the value in the key's unit.
    let ranged = e.contains(&format!("`{}", key.path)) && e.contains(" = ");
    let numeric = matches!(
        key.kind,
        Kind::Number { .. } | Kind::Numbers { .. } | Kind::Vectors { .. }
    );
    if ranged
        && numeric
        && !key.unit.is_empty()
        && e.contains("must lie in")
        && !e.contains(key.unit)
    {
        return Err(format!("the refusal gives no unit ({}): {e}", key.unit));
    }
    Ok(())
}

/// Runs a model: 0.5 s at rest, a launch, 6 s after it.
struct Run;

impl ModelVisitor for Run {
    type Output = Result<(u64, bool), String>;

    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let dt_ns = model.dt_ns();
        let fire = 500_000_000u64.div_ceil(dt_ns);
        let last = fire + 6_000_000_000u64.div_ceil(dt_ns);
        let (tx, rx) = command_queue(8);
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::AtTick(fire),
            id: 1,
        })
        .map_err(|_| "queue")?;
        let events = Handoff::<Event>::new(65_536);
        let mut exec = Executive::new(model, last, Some(rx), events.clone());
        struct Sink {
            settling: Settling,
            bad: Option<String>,
            fire: u64,
        }
        impl rt_core::FrameSink for Sink {
            fn publish(&mut self, f: &MotionFrame) -> bool {
                self.settling.note(f);
                let b = [&f.truck, &f.launcher];
                let finite = b.iter().all(|b| {
                    b.acceleration_m_per_s2
                        .iter()
                        .chain(&b.angular_velocity_rad_per_s)
                        .chain(&b.position_m)
                        .all(|v| v.is_finite())
                });
                if self.bad.is_none() {
                    if f.flags & flags::FAULT != 0 || !finite {
                        self.bad = Some(format!("tick {}: a fault or a value not finite", f.tick));
                    } else if f.tick < self.fire
                        && b.iter().any(|b| {
                            b.acceleration_m_per_s2
                                .iter()
                                .chain(&b.angular_velocity_rad_per_s)
                                .any(|v| v.abs() > 1e-6)
                        })
                    {
                        self.bad = Some(format!("tick {}: moving before the launch", f.tick));
                    }
                }
                true
            }
        }
        let mut sink = Sink {
            settling: Settling::new(dt_ns),
            bad: None,
            fire,
        };
        exec.run_offline(0, &mut sink);
        if let Some(b) = sink.bad {
            return Err(b);
        }
        let mut faults = 0;
        while let Some(e) = events.pop() {
            if matches!(e, Event::Fault { .. }) {
                faults += 1;
            }
        }
        if faults > 0 {
            return Err(format!("{faults} fault events"));
        }
        let not_settled = match sink.settling.verdict() {
            None => return Err("the launch was not seen".into()),
            Some(Verdict::Settled { .. }) => false,
            Some(Verdict::NotSettled { left_s, .. }) => {
                let modes = exec.model().linearised().clone();
                let modes = rt_core::modal::modes(&modes).map_err(|e| e.to_string())?;
                match rt_core::settle::explain(&modes, left_s) {
                    Why::SlowMode { .. } => true,
                    why => return Err(format!("not settled 6 s after the launch, and {why}")),
                }
            }
        };
        Ok((exec.stats().ticks, not_settled))
    }
}

fn run_model(p: &motion_profiles::Profile) -> Result<(u64, bool), String> {
    motion_profiles::build(p, p.dt_ns(), Run)
        .map_err(|e| format!("accepted, but the model cannot be built: {e}"))?
}

/// A platform: engage, hostile motion, park, e-stop, engage, park — every
/// tick through the checker.
fn run_platform(p: &motion_profiles::PlatformProfile) -> Result<u64, String> {
    let dt_ns = 1_000_000u64;
    let dt = 1e-3;
    let cfg = p.config.clone();
    let mut c = Cueing::new(cfg.clone(), dt_ns).map_err(|e| e.to_string())?;
    let mut chk = Checker::new(&cfg, dt);
    let mut pr = Promises::new(&c);
    let mut rng = Rng::new(7);
    let limit = (cfg.park_time_s / dt).ceil() as u64 + 2;
    let engage = c.bounds().engage_ticks() + 2;
    let mut k = 0u64;
    let mut tick = |c: &mut Cueing, pr: &mut Promises, k: &mut u64, a: [f64; 6]| {
        let b = common::kinematics(&a);
        let (sp, _) = c.tick(&b, &b, 0, true);
        chk.check(*k, &sp)?;
        pr.tick(c, *k)?;
        *k += 1;
        Ok::<(), String>(())
    };
    pr.command(&mut c, k, PlatformCommand::Engage)?;
    for _ in 0..engage {
        tick(&mut c, &mut pr, &mut k, [0.0; 6])?;
    }
    if c.state() != PlatformState::Active {
        return Err(format!("not active after engage: {:?}", c.state()));
    }
    for phase in 0..3 {
        for t in 0..2000 {
            let s = (t as f64 * 0.006).sin();
            let a: [f64; 6] = std::array::from_fn(|i| {
                if phase == 0 {
                    30.0 * s * (i as f64 + 1.0)
                } else {
                    rng.range(-50.0, 50.0)
                }
            });
            tick(&mut c, &mut pr, &mut k, a)?;
        }
        let cmd = if phase == 1 {
            PlatformCommand::EStop
        } else {
            PlatformCommand::Park
        };
        pr.command(&mut c, k, cmd)?;
        for _ in 0..limit {
            tick(&mut c, &mut pr, &mut k, [0.0; 6])?;
        }
        if c.state() != PlatformState::Parked {
            return Err(format!("not parked after {cmd:?}: {:?}", c.state()));
        }
        pr.command(&mut c, k, PlatformCommand::Engage)?;
        for _ in 0..engage {
            tick(&mut c, &mut pr, &mut k, [0.0; 6])?;
        }
    }
    Ok(k)
}

/// A random case: one to four keys of one file, each scaled by a factor
/// log-uniform in 10^±8 (a quarter of the time) or mutated as the listed
/// cases are.
fn random_case(singles: &[Case], rng: &mut Rng) -> Case {
    let first = &singles[rng.below(singles.len() as u64) as usize];
    let same: Vec<&Case> = singles.iter().filter(|c| c.file == first.file).collect();
    let n = 1 + rng.below(4) as usize;
    let mut edits = Vec::new();
    for _ in 0..n {
        let c = same[rng.below(same.len() as u64) as usize];
        let (key, m) = c.edits[0];
        let numeric = !matches!(key.kind, Kind::Choice(_) | Kind::Text { .. });
        let m = if numeric && rng.chance(0.75) {
            Mutation::Scale(10f64.powf(rng.range(-8.0, 8.0)))
        } else {
            m
        };
        if !edits
            .iter()
            .any(|(k, _): &(Key, Mutation)| k.path == key.path)
        {
            edits.push((key, m));
        }
    }
    Case {
        file: first.file,
        text: first.text,
        platform: first.platform,
        edits,
    }
}

#[test]
fn every_bad_value_of_every_bundled_key_is_refused_by_name_or_runs_keeping_every_promise() {
    let mut cases = all_cases();
    let env = std::env::var("LAUNCHSIM_FUZZ_PROFILE_CASES").unwrap_or_else(|_| "all".into());
    let seed = std::env::var("LAUNCHSIM_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let total = cases.len();
    if env != "all" {
        let n: usize = env
            .parse()
            .expect("LAUNCHSIM_FUZZ_PROFILE_CASES: a number or `all`");
        let mut rng = Rng::new(seed);
        for i in 0..cases.len() {
            let j = i + rng.below((cases.len() - i) as u64) as usize;
            cases.swap(i, j);
        }
        cases.truncate(n);
    }
    // Random cases after the listed ones (scripts/fuzz-profiles): one to
    // four keys of a file at once, each scaled by 10^±8 or given a special
    // value, for this many seconds.
    let random_s: u64 = std::env::var("LAUNCHSIM_FUZZ_PROFILE_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let listed = cases.len();
    let t0 = Instant::now();
    let (mut refused, mut accepted, mut ticks, mut slow) = (0u64, 0u64, 0u64, 0u64);
    let mut longest = (Duration::ZERO, String::new());
    let mut failures = Vec::new();
    let mut rng = Rng::new(seed ^ 0x5eed);
    let singles = all_cases();
    let mut k = 0usize;
    loop {
        let c = if k < listed {
            cases[k].clone()
        } else if t0.elapsed().as_secs() < random_s {
            random_case(&singles, &mut rng)
        } else {
            break;
        };
        k += 1;
        match case(&c) {
            Ok(o) => {
                refused += u64::from(o.refused);
                accepted += u64::from(o.accepted);
                slow += u64::from(o.not_settled);
                ticks += o.ticks;
                if o.load > longest.0 {
                    longest = (o.load, c.name());
                }
            }
            Err(e) => {
                eprintln!("PROFILE FUZZ FAILURE {}: {e}", c.name());
                failures.push(c.name());
            }
        }
    }
    println!(
        "PROFILE FUZZ cases {k} ({listed} of the {total} listed, {} random): refused {refused}, accepted {accepted} ({slow} not settled in 6 s, each for a mode too slow), {ticks} ticks, in {:.1} s; the longest load {:.1} ms ({})",
        k - listed,
        t0.elapsed().as_secs_f64(),
        longest.0.as_secs_f64() * 1e3,
        longest.1
    );
    assert!(failures.is_empty(), "failing cases: {failures:?}");
    assert!(refused > 0 && accepted > 0, "both ends exercised");
}
