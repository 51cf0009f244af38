//! The paced fuzzer (issue 29): hostile real-time runs of the driver, a
//! seed each — a bundled model, a random length, overrun policy and
//! recording split, now and then an output to a controller (a UDP sink)
//! or a SIGTERM; live commands from clients at random times (fire, engage,
//! park, e-stop, abort, reset, set-isolation with sane and with cycling
//! gains) and stalls of the whole driver (SIGSTOP, 30-600 ms) at random
//! times, the end included. Every run must: exit 0; answer every command
//! (the client exits 0 or 1 with the driver's reason, never "no answer");
//! end parked when it parks at its end (an output, a signal); record every
//! frame it published inside the platform's limits and usable stroke; and
//! re-simulate, part by part, bit for bit (the drops and the commands
//! included).
//!
//! The test command runs `LAUNCHSIM_FUZZ_PACED_CASES` (default 4) cases,
//! two at once; `scripts/fuzz-paced SECONDS` runs them for longer and prints the
//! figures. No DDS (`--no-ros`): iceoryx2 and files only.

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

/// A deterministic generator (xorshift64*): a failing case is its seed.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// Something done to the running driver at a time after it publishes.
#[derive(Clone, Debug)]
enum Act {
    Client(Vec<String>),
    Stall(f64),
    Term,
}

/// One case's plan.
#[derive(Debug)]
struct Plan {
    seed: u64,
    args: Vec<String>,
    output: bool,
    acts: Vec<(f64, Act)>,
}

fn plan(seed: u64) -> Plan {
    let mut r = Rng::new(seed);
    let profile = ["mfu", "bm21", "ags17", "ww4"][r.below(4) as usize];
    let duration_s = r.range(3.0, 6.0);
    let mut args: Vec<String> = vec![
        "--profile".into(),
        profile.into(),
        "--duration".into(),
        format!("{}ms", (duration_s * 1e3) as u64),
        "--no-ros".into(),
        "--no-foxglove".into(),
    ];
    if r.chance(0.8) {
        args.push("--no-rt".into());
    }
    if r.chance(0.5) {
        args.extend(["--overrun".into(), "skip".into()]);
    } else {
        args.extend(["--max-late".into(), r.below(30).to_string()]);
    }
    args.extend([
        "--split-every".into(),
        ["0s", "1s", "1500ms", "2s"][r.below(4) as usize].into(),
    ]);
    if r.chance(0.7) {
        args.extend(["--engage-at".into(), format!("{}ms", r.below(1000))]);
    }
    let output = r.chance(0.5);
    let mut acts = Vec::new();
    // Commands until a second before the end (after it the driver may be
    // gone: a client would rightly find no driver).
    let verbs: &[&[&str]] = &[
        &["fire"],
        &["engage"],
        &["park"],
        &["estop"],
        &["abort"],
        &["reset"],
        &["fire", "--after", "200ms"],
    ];
    for _ in 0..r.below(12) {
        let t = r.range(0.0, (duration_s - 1.0).max(0.1));
        let mut v: Vec<String> = verbs[r.below(verbs.len() as u64) as usize]
            .iter()
            .map(|s| s.to_string())
            .collect();
        if profile == "ww4" && r.chance(0.3) {
            let gains = ["-1,-0.5", "-1,-3", "0,0", "-1,1.5"][r.below(4) as usize];
            v = vec![
                "set-isolation".into(),
                "active".into(),
                "--gains".into(),
                gains.into(),
            ];
        }
        acts.push((t, Act::Client(v)));
    }
    for _ in 0..1 + r.below(3) {
        // Anywhere, the end included.
        let t = r.range(0.0, duration_s + 0.5);
        acts.push((t, Act::Stall(r.range(0.03, 0.6))));
    }
    if r.chance(0.2) {
        acts.push((r.range(0.5, duration_s), Act::Term));
    }
    acts.sort_by(|a, b| a.0.total_cmp(&b.0));
    Plan {
        seed,
        args,
        output,
        acts,
    }
}

/// What one case did.
#[derive(Debug, Default)]
struct Outcome {
    frames: u64,
    commands: u64,
    stalls: u64,
    dropped: bool,
}

fn run_case(p: &Plan) -> Result<Outcome, String> {
    let dir = common::temp_dir(&format!("paced_fuzz_{}", p.seed));
    let rec = dir.join("rec");
    std::fs::create_dir_all(&rec).map_err(|e| e.to_string())?;
    let prefix = common::iox_prefix(&format!("pf{}", p.seed));
    let sink = common::UdpSink::start();
    let port = sink.port;
    let mut c = common::launchsim();
    c.arg("run")
        .args(&p.args)
        .arg("--record-dir")
        .arg(&rec)
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    if p.output {
        c.arg("--output")
            .arg(format!("motion4sim-position:udp:127.0.0.1:{port}"));
    }
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    let mut child = c.spawn().map_err(|e| e.to_string())?;
    let pid = child.id() as libc::pid_t;
    // Wait for the driver's iceoryx2 services.
    common::wait_for_driver(&prefix);
    let t0 = Instant::now();
    let mut o = Outcome::default();
    let mut clients = Vec::new();
    let mut termed = false;
    // A client started shortly before a signal may find the driver gone.
    let term_at = p
        .acts
        .iter()
        .find(|(_, a)| matches!(a, Act::Term))
        .map(|(t, _)| *t);
    for (t, act) in &p.acts {
        let at = Duration::from_secs_f64(*t);
        if let Some(w) = at.checked_sub(t0.elapsed()) {
            std::thread::sleep(w);
        }
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            break;
        }
        match act {
            // A stopping driver goes away: a client after the signal could
            // rightly find none.
            Act::Client(_) if termed => {}
            Act::Client(v) => {
                let h = common::launchsim()
                    .args(v)
                    .args(["--timeout", "3s"])
                    .env("LAUNCHSIM_IOX_PREFIX", &prefix)
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| e.to_string())?;
                let late = term_at.is_some_and(|tt| *t > tt - 1.0);
                clients.push((v.join(" "), h, late));
                o.commands += 1;
            }
            Act::Stall(s) => {
                // SAFETY: signals to our own child.
                unsafe { libc::kill(pid, libc::SIGSTOP) };
                std::thread::sleep(Duration::from_secs_f64(*s));
                unsafe { libc::kill(pid, libc::SIGCONT) };
                o.stalls += 1;
            }
            Act::Term => {
                unsafe { libc::kill(pid, libc::SIGTERM) };
                termed = true;
            }
        }
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    drop(sink);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let ctx = || format!("{p:?}\n{stdout}\n{stderr}");
    if !out.status.success() || stderr.contains("panicked") {
        return Err(format!("the driver failed: {}", ctx()));
    }
    for (what, h, late) in clients {
        let r = h.wait_with_output().map_err(|e| e.to_string())?;
        let code = r.status.code();
        let answered = matches!(code, Some(0) | Some(1)) || (late && code == Some(3));
        if !answered {
            return Err(format!(
                "`{what}` was not answered (exit {code:?}: {}) {}",
                String::from_utf8_lossy(&r.stderr).trim(),
                ctx()
            ));
        }
    }
    if (p.output || termed) && !stdout.contains("parked at the end") {
        return Err(format!("not parked at the end: {}", ctx()));
    }
    o.dropped = stdout.contains("dropped") && !stdout.contains("dropped 0");
    let mut parts: Vec<PathBuf> = std::fs::read_dir(&rec)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    parts.sort();
    if parts.is_empty() {
        return Err(format!("no recording: {}", ctx()));
    }
    for part in &parts {
        o.frames += check_part(part).map_err(|e| format!("{}: {e}\n{}", part.display(), ctx()))?;
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(o)
}

/// A part: it re-simulates bit for bit, and every frame's platform
/// setpoint is inside the DOF limits and the usable stroke of the platform
/// it recorded. Gives its frames.
fn check_part(part: &Path) -> Result<u64, String> {
    let o = common::launchsim()
        .arg("resim")
        .arg(part)
        .output()
        .map_err(|e| e.to_string())?;
    if !o.status.success() {
        return Err(format!(
            "does not re-simulate: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        ));
    }
    let rec = recordings::reader::read_file(part).map_err(|e| e.to_string())?;
    let text = rec
        .attachments
        .iter()
        .find(|(n, _)| n == "platform.toml")
        .map(|(_, d)| String::from_utf8_lossy(d).into_owned())
        .ok_or("no platform.toml attached")?;
    let dt_ns: u64 = rec.metadata["launchsim"]["dt_ns"]
        .parse()
        .map_err(|_| "dt_ns")?;
    let cfg = motion_profiles::platform::platform_from_text("platform.toml", &text, dt_ns)
        .map_err(|e| e.to_string())?
        .config;
    let (lo, hi) = cfg.actuators.usable_stroke(cfg.stroke_margin_m);
    let h = cfg.geometry.neutral_height_m;
    let gate = cfg.gate_limits();
    for f in &rec.frames {
        let s = &f.platform;
        for (i, l) in s.actuator_length_m.iter().enumerate() {
            if !(*l >= lo - 1e-12 && *l <= hi + 1e-12) {
                return Err(format!(
                    "tick {}: actuator {} at {l} m, outside the usable stroke [{lo}, {hi}] m",
                    f.tick,
                    i + 1
                ));
            }
        }
        let pose = [
            s.position_m[0],
            s.position_m[1],
            s.position_m[2] - h,
            s.rpy_rad[0],
            s.rpy_rad[1],
            s.rpy_rad[2],
        ];
        for (i, (p, l)) in pose.iter().zip(&gate).enumerate() {
            if !(*p >= l.min - 1e-12 && *p <= l.max + 1e-12) {
                return Err(format!(
                    "tick {}: DOF {i} at {p}, outside [{}, {}]",
                    f.tick, l.min, l.max
                ));
            }
        }
    }
    Ok(rec.frames.len() as u64)
}

#[test]
fn hostile_paced_runs_keep_every_limit_answer_every_command_park_at_their_end_and_resimulate() {
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<u64>().ok());
    let seconds = env("LAUNCHSIM_FUZZ_PACED_SECONDS");
    let cases = env("LAUNCHSIM_FUZZ_PACED_CASES").unwrap_or(4);
    let first = env("LAUNCHSIM_FUZZ_SEED").unwrap_or(1);
    let t0 = Instant::now();
    let (mut n, mut frames, mut commands, mut stalls, mut drops) = (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut failures = Vec::new();
    let mut seed = first;
    loop {
        let done = match seconds {
            Some(s) => t0.elapsed().as_secs() >= s,
            None => n >= cases,
        };
        if done {
            break;
        }
        // Two at once (the machine's cores), never more.
        let batch: Vec<u64> = (seed..seed + 2).collect();
        seed += 2;
        let runs: Vec<_> = batch
            .iter()
            .map(|&s| std::thread::spawn(move || (s, run_case(&plan(s)))))
            .collect();
        for r in runs {
            let (s, r) = r.join().expect("the case's thread");
            n += 1;
            match r {
                Ok(o) => {
                    frames += o.frames;
                    commands += o.commands;
                    stalls += o.stalls;
                    drops += u64::from(o.dropped);
                }
                Err(e) => {
                    eprintln!("PACED FUZZ FAILURE seed {s}: {e}");
                    failures.push(s);
                }
            }
        }
    }
    println!(
        "PACED FUZZ runs {n}: {frames} frames recorded, {commands} live commands, {stalls} stalls ({drops} runs dropped ticks), in {:.0} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(failures.is_empty(), "failing seeds: {failures:?}");
}
