//! Outputs to platform controllers (issue 18), end to end: `launchsim run
//! --output …` against stand-in controllers (`tests/peers/controller_standin.py`)
//! that implement each documented protocol — the Moog's state machine and
//! its answers, motion4sim's Position and Direct packets, a user template —
//! over 127.0.0.1 UDP and a pseudo-terminal pair, parse every byte launchsim
//! sends and check it against the layout and the platform profile's limits
//! (the velocity and acceleration implied by consecutive packets included).
//! No DDS here (`--no-ros`).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use common::{Guard, launchsim, output, read, root, spawn, temp_dir, wait_until};
use serde_json::Value;

const PLATFORM: &str = "motion-profiles/platforms/hexapod-6dof.toml";

/// A stand-in controller: its process, its report file, where it listens.
struct StandIn {
    child: Guard,
    report: PathBuf,
    /// `udp 127.0.0.1 PORT` or `serial /dev/pts/N`.
    address: String,
}

fn stand_in(dir: &Path, tag: &str, protocol: &str, args: &[&str]) -> StandIn {
    let ready = dir.join(format!("{tag}.ready"));
    let report = dir.join(format!("{tag}.json"));
    let _ = std::fs::remove_file(&ready);
    let mut c = Command::new("python3");
    c.arg(common::peer("controller_standin.py"))
        .arg(protocol)
        .arg("--ready-file")
        .arg(&ready)
        .arg("--report")
        .arg(&report)
        .arg("--platform")
        .arg(root().join(PLATFORM))
        .args(args)
        .stdin(Stdio::null());
    let child = spawn(c);
    wait_until(Duration::from_secs(10), "the stand-in's ready file", || {
        ready.exists()
    });
    StandIn {
        child,
        report,
        address: read(&ready).trim().to_string(),
    }
}

impl StandIn {
    /// `HOST:PORT` (UDP) or the pty's path.
    fn target(&self) -> String {
        let parts: Vec<&str> = self.address.split_whitespace().collect();
        match parts.as_slice() {
            ["udp", host, port] => format!("udp:{host}:{port}"),
            ["serial", path] => format!("serial:{path}@115200"),
            _ => panic!("stand-in address {:?}", self.address),
        }
    }

    /// Its report so far (rewritten every 0.5 s).
    fn live(&self) -> Option<Value> {
        serde_json::from_str(&std::fs::read_to_string(&self.report).ok()?).ok()
    }

    /// Stops it (SIGTERM) and reads its final report.
    fn finish(mut self) -> Value {
        let c = self.child.take();
        // SAFETY: kill(2) on our own child's pid.
        unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
        let (ok, out, err) = output(c);
        assert!(ok, "the stand-in failed: {out}{err}");
        let r: Value = serde_json::from_str(&read(&self.report)).expect("report");
        assert_eq!(r["final"], true, "final report");
        r
    }
}

/// A paced run without DDS or iceoryx2, recording into `dir/rec`.
fn run(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let o = launchsim()
        .args([
            "run",
            "--no-ros",
            "--no-iceoryx",
            "--no-rt",
            "--no-foxglove",
            "--max-late",
            "10000",
            "--record-dir",
        ])
        .arg(dir.join("rec"))
        .args(args)
        .output()
        .expect("run");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Every check of the stand-in passed, and it saw motion.
fn assert_clean(r: &Value, what: &str) {
    assert_eq!(
        r["violation_count"], 0,
        "{what}: violations {}",
        r["violations"]
    );
    assert_eq!(r["malformed"], 0, "{what}: malformed packets");
    assert!(
        r["packets"].as_u64().unwrap_or(0) > 100,
        "{what}: {}",
        r["packets"]
    );
}

fn states(r: &Value) -> Vec<String> {
    r["states"]
        .as_array()
        .map(|v| {
            v.iter()
                .map(|s| s["state"].as_str().unwrap_or("?").to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// The recording's `/diagnostics` statuses named `name`: (level, message).
fn diagnostics(file: &Path, name: &str) -> Vec<(u8, String)> {
    let bytes = std::fs::read(file).expect("recording");
    let mut v = Vec::new();
    for m in mcap::MessageStream::new(&bytes).expect("mcap") {
        let m = m.expect("message");
        if m.channel.topic != "/diagnostics" {
            continue;
        }
        let a: bridges::ros::msgs::DiagnosticArray =
            recordings::reader::decode_cdr(&m.data).expect("a DiagnosticArray");
        for s in a.status.iter().filter(|s| s.name == name) {
            v.push((s.level, s.message.clone()));
        }
    }
    v
}

fn ratio(r: &Value, table: &str, dof: &str) -> f64 {
    r[table][dof].as_f64().unwrap_or(0.0)
}

#[test]
fn a_moog_is_engaged_driven_through_a_launch_and_parked_with_every_packet_valid() {
    let dir = temp_dir("out_moog");
    let m = stand_in(&dir, "moog", "moog", &[]);
    let (ok, out, err) = run(
        &dir,
        &[
            "--duration",
            "7s",
            "--engage-at",
            "0.3s",
            "--fire-at",
            "3s",
            "--park-at",
            "4.5s",
            "--output",
            &format!("moog:{}", m.target()),
        ],
    );
    assert!(ok, "{out}{err}");
    let r = m.finish();
    assert_clean(&r, "moog");
    assert_eq!(r["first_was_dof_mode"], true);
    assert_eq!(
        states(&r),
        ["POWER_UP", "IDLE", "STANDBY", "ENGAGED", "PARKING", "IDLE"],
        "the Moog's documented sequence"
    );
    assert_eq!(r["final_state"], "IDLE");
    // The launch moved it, within the limits between samples.
    assert!(r["engaged_motion_packets"].as_u64().unwrap_or(0) > 150);
    let heave = ratio(&r, "acceleration_ratio", "heave");
    assert!(
        heave > 0.1 && heave <= 1.0,
        "heave acceleration ratio {heave}"
    );
    assert!((r["mean_motion_rate_hz"].as_f64().unwrap_or(0.0) - 60.0).abs() < 6.0);
    assert!(
        out.contains("health: waiting (waiting for the controller's first answer) → ready"),
        "{out}"
    );
    assert!(out.contains("controller down at the end"), "{out}");
    // Every change is an event of the recording, and it re-simulates.
    let file = common::one_file(&dir.join("rec"));
    let rec = recordings::reader::read_file(&file).expect("reads");
    let reports: Vec<String> = rec
        .events
        .iter()
        .filter(|e| {
            e.command_kind as u32 == bridges::wire::command_kind::OUTPUT
                && e.kind as u32 == bridges::wire::event_kind::APPLIED
        })
        .map(|e| e.text.clone())
        .collect();
    let heads: Vec<&str> = reports
        .iter()
        .map(|r| r.split(" at ").next().unwrap_or(""))
        .collect();
    assert_eq!(
        heads,
        [
            "output 1 waiting: waiting for the controller's first answer",
            "output 1 ready: controller healthy",
            "output 1 waiting: the controller is still parking",
            "output 1 ready: controller healthy",
        ],
        "{reports:?}"
    );
    common::resim_ok(&file);
    let d = diagnostics(&file, "launchsim: output 1");
    assert!(!d.is_empty() && d.iter().all(|(l, _)| *l <= 1), "{d:?}");
}

#[test]
fn a_controller_fault_estops_flags_refuses_engage_until_cleared_and_resimulates() {
    let dir = temp_dir("out_fault");
    let m = stand_in(
        &dir,
        "moog",
        "moog",
        &["--fault-after", "1", "--fault-clears-after", "4"],
    );
    let (ok, out, err) = run(
        &dir,
        &[
            "--duration",
            "9s",
            "--engage-at",
            "0.3s",
            "--fire-at",
            "1.5s",
            "--engage-at",
            "5s",
            "--engage-at",
            "7.5s",
            "--output",
            &format!("moog:{}", m.target()),
        ],
    );
    assert!(ok, "{out}{err}");
    let r = m.finish();
    assert_eq!(r["violation_count"], 0, "{}", r["violations"]);
    let s = states(&r);
    assert!(s.contains(&"FAULT".to_string()), "{s:?}");
    // After the fault the Moog got PARK, and later a second engage.
    assert!(
        r["mcw_counts"]["PARK"].as_u64().unwrap_or(0) > 10,
        "{}",
        r["mcw_counts"]
    );
    assert!(
        out.contains(
            "platform refused: output 1's controller faulted (the controller reports a fault): engage once it is healthy"
        ),
        "{out}"
    );
    assert!(out.contains("e-stop took"), "{out}");
    assert!(
        out.contains("fault (the controller reports a fault) → ready (controller healthy)"),
        "{out}"
    );
    assert_eq!(
        s.iter().filter(|x| *x == "ENGAGED").count(),
        2,
        "engaged again once healthy: {s:?}"
    );
    let file = common::one_file(&dir.join("rec"));
    let rec = recordings::reader::read_file(&file).expect("reads");
    // PLATFORM_FAULT from the fault's tick until the output reported ready.
    let fault_tick = rec
        .events
        .iter()
        .filter(|e| e.kind as u32 == bridges::wire::event_kind::APPLIED)
        .find(|e| e.text.starts_with("output 1 fault"))
        .map(|e| e.tick)
        .expect("a fault event");
    let ready_tick = rec
        .events
        .iter()
        .filter(|e| e.kind as u32 == bridges::wire::event_kind::APPLIED)
        .filter(|e| e.text.starts_with("output 1 ready") && e.tick > fault_tick)
        .map(|e| e.tick)
        .min()
        .expect("ready again");
    assert!(ready_tick > fault_tick);
    for f in &rec.frames {
        let flagged = f.flags & rt_core::frame::flags::PLATFORM_FAULT != 0;
        assert_eq!(
            flagged,
            (fault_tick..ready_tick).contains(&f.tick),
            "tick {}",
            f.tick
        );
    }
    common::resim_ok(&file);
    let d = diagnostics(&file, "launchsim: output 1");
    assert!(
        d.iter()
            .any(|(l, m)| *l == 2 && m.contains("the controller reports a fault")),
        "an ERROR on /diagnostics: {d:?}"
    );
}

#[test]
fn a_silent_and_a_garbling_controller_are_faults() {
    for (mode, cause) in [
        (
            "--silent-after",
            "no answer from the controller within the watchdog time",
        ),
        (
            "--garbage-after",
            "malformed answers from the controller past the threshold",
        ),
    ] {
        let dir = temp_dir(&format!("out_{}", &mode[2..]));
        let m = stand_in(&dir, "moog", "moog", &[mode, "1"]);
        let (ok, out, err) = run(
            &dir,
            &[
                "--duration",
                "4s",
                "--engage-at",
                "0.3s",
                "--output",
                &format!("moog:{}", m.target()),
            ],
        );
        assert!(ok, "{out}{err}");
        let r = m.finish();
        assert_eq!(r["violation_count"], 0, "{mode}: {}", r["violations"]);
        assert!(out.contains(&format!("→ fault ({cause})")), "{mode}: {out}");
        assert!(out.contains("e-stop took"), "{mode}: {out}");
        if mode == "--garbage-after" {
            let malformed: u64 = out
                .split(" valid / ")
                .nth(1)
                .and_then(|t| t.split(' ').next())
                .and_then(|n| n.parse().ok())
                .expect("the output's line");
            assert!(malformed >= 5, "{out}");
        }
    }
}

#[test]
fn motion4sim_and_a_template_run_at_once_over_udp_and_serial_ptys() {
    let dir = temp_dir("out_m4s");
    let frame = "[A<Axis1a>][B<Axis2a>][C<Axis3a>][D<Axis4a>][E<Axis5a>][F<Axis6a>]<13><10>";
    let pos = stand_in(&dir, "pos", "m4s-position", &["--rate-hz", "100"]);
    let direct = stand_in(
        &dir,
        "direct",
        "m4s-direct",
        &["--serial", "--rate-hz", "100"],
    );
    let tpl = stand_in(
        &dir,
        "tpl",
        "template",
        &[
            "--serial",
            "--rate-hz",
            "50",
            "--template",
            frame,
            "--bits",
            "10",
        ],
    );
    let (ok, out, err) = run(
        &dir,
        &[
            "--duration",
            "6s",
            "--engage-at",
            "0.3s",
            "--fire-at",
            "3s",
            "--output",
            &format!("motion4sim-position:{}", pos.target()),
            "--output",
            &format!("motion4sim-direct:{}", direct.target()),
            "--output",
            &format!("template:{},rate_hz=50,bits=10,frame={frame}", tpl.target()),
        ],
    );
    assert!(ok, "{out}{err}");
    let park = motion_profiles::load_platform("hexapod-6dof", 1_000_000)
        .expect("platform")
        .config
        .park_heave_m;
    let mut last_heave = -2.0;
    for (name, s) in [("position", pos), ("direct", direct), ("template", tpl)] {
        let r = s.finish();
        assert_clean(&r, name);
        if name == "position" {
            last_heave = r["last_values"]["heave"].as_f64().expect("last heave");
            assert!(
                (last_heave - park).abs() < 1e-4,
                "ends at the park pose: heave {last_heave} vs {park}"
            );
        }
        if name != "position" {
            assert_eq!(r["resyncs"], 0, "{name}: a clean byte stream");
        }
        let table = if name == "position" {
            "heave"
        } else {
            "actuator1"
        };
        let v = ratio(&r, "velocity_ratio", table);
        assert!(v > 0.01 && v <= 1.0, "{name}: {table} velocity ratio {v}");
    }
    assert_eq!(out.matches("send failures").count(), 3, "{out}");
    // The planned end parked the platform first (no park was asked for):
    // the last packets are the park pose.
    assert!(out.contains("platform parked: park took"), "{out}");
    assert!((last_heave - park).abs() < 1e-4);
}

#[test]
fn sigterm_parks_the_controller_before_the_driver_stops() {
    let dir = temp_dir("out_sigterm");
    let m = stand_in(&dir, "moog", "moog", &[]);
    let mut c = launchsim();
    c.args([
        "run",
        "--no-ros",
        "--no-iceoryx",
        "--no-rt",
        "--no-foxglove",
        "--no-record",
        "--duration",
        "60s",
        "--engage-at",
        "0.3s",
        "--output",
    ])
    .arg(format!("moog:{}", m.target()));
    let mut g = spawn(c);
    wait_until(Duration::from_secs(20), "the Moog engaged", || {
        m.live()
            .is_some_and(|r| states(&r).contains(&"ENGAGED".to_string()))
    });
    let child = g.take();
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let (ok, out, err) = output(child);
    assert!(ok, "{out}{err}");
    let r = m.finish();
    assert_eq!(r["violation_count"], 0, "{}", r["violations"]);
    let s = states(&r);
    assert_eq!(s.last().map(String::as_str), Some("IDLE"), "{s:?}");
    assert!(s.contains(&"PARKING".to_string()), "{s:?}");
    assert!(out.contains("stopped by signal"), "{out}");
    assert!(out.contains("controller down at the end"), "{out}");
    assert!(out.contains("platform parked"), "{out}");
}

#[test]
fn a_scripted_engage_at_zero_waits_for_the_moog_to_be_ready_and_is_applied() {
    // Issue 29: `--engage-at 0s` with a Moog was refused because the
    // controller had not answered yet; the run now waits for it (bounded).
    let dir = temp_dir("out_wait_ready");
    let m = stand_in(&dir, "moog", "moog", &[]);
    let (ok, out, err) = run(
        &dir,
        &[
            "--duration",
            "4s",
            "--engage-at",
            "0s",
            "--output",
            &format!("moog:{}", m.target()),
        ],
    );
    assert!(ok, "{out}{err}");
    let r = m.finish();
    assert_clean(&r, "moog");
    assert!(
        out.contains("waiting for the outputs' controllers to be ready")
            && out.contains("outputs ready after"),
        "{out}"
    );
    assert!(
        !out.contains("not ready"),
        "the engage was not refused: {out}"
    );
    assert!(
        states(&r).contains(&"ENGAGED".to_string()),
        "{:?}",
        states(&r)
    );
}

#[test]
fn a_controller_that_never_answers_stops_a_scripted_engage_before_the_loop() {
    let dir = temp_dir("out_wait_silent");
    let sink = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind");
    let port = sink.local_addr().expect("addr").port();
    let (ok, out, err) = run(
        &dir,
        &[
            "--duration",
            "2s",
            "--engage-at",
            "0s",
            "--wait-outputs",
            "1s",
            "--output",
            &format!("moog:127.0.0.1:{port}"),
        ],
    );
    assert!(!ok, "{out}{err}");
    assert!(
        err.contains("output 1 (")
            && err.contains("not ready after 1.0 s")
            && err.contains("the loop did not start"),
        "{err}"
    );
}

#[test]
fn engage_waits_for_a_controller_that_never_answered() {
    let dir = temp_dir("out_silent_start");
    let sink = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind");
    let port = sink.local_addr().expect("addr").port();
    // Many commands queued ahead of the engage at tick 0: the output's
    // first report still comes first (the run asked not to wait for it).
    let mut args: Vec<String> = vec![
        "--duration".into(),
        "2s".into(),
        "--wait-outputs".into(),
        "0s".into(),
    ];
    for k in 0..31 {
        args.push("--fire-at".into());
        args.push(format!("{}ms", 1000 + 10 * k));
    }
    args.extend(["--engage-at", "0s", "--output"].map(String::from));
    args.push(format!("moog:127.0.0.1:{port}"));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (ok, out, err) = run(&dir, &refs);
    assert!(ok, "{out}{err}");
    assert!(
        out.contains("output 1's controller not ready (waiting for the controller's first answer)"),
        "{out}"
    );
    assert!(out.contains("parked at the end"), "{out}");
    assert!(out.contains("controller never answered"), "{out}");
    let mut buf = [0u8; 64];
    sink.set_nonblocking(true).expect("nonblocking");
    let n = sink.recv(&mut buf).expect("DOF_MODE packets arrived");
    assert_eq!(n, 32);
    assert_eq!(
        u32::from_be_bytes([buf[0], buf[1], buf[2], buf[3]]),
        170,
        "DOF_MODE"
    );
}

#[test]
fn bad_outputs_are_refused_at_start_naming_the_key() {
    let dir = temp_dir("out_bad");
    let taken = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind");
    let port = taken.local_addr().expect("addr").port();
    let in_use = format!("moog:127.0.0.1:991,from=127.0.0.1:{port}");
    for (spec, key, what) in [
        (
            "hexapod9000:127.0.0.1:991",
            "--output 1: kind",
            "unknown output kind",
        ),
        (
            "moog:no-such-host.invalid:991",
            "--output 1: to",
            "does not resolve",
        ),
        (in_use.as_str(), "--output 1: from", "port in use"),
        (
            "motion4sim-direct:serial:/dev/no-such-tty@115200",
            "--output 1: to",
            "does not exist",
        ),
        (
            "template:127.0.0.1:5000,frame=<Axis1a><Foo>",
            "--output 1: frame",
            "<Foo>",
        ),
        (
            "template:127.0.0.1:5000,bits=33,frame=<Axis1a>",
            "--output 1: bits",
            "33",
        ),
        (
            "moog:127.0.0.1:991,colour=red",
            "--output",
            "unknown key \"colour\"",
        ),
    ] {
        let (ok, out, err) = run(&dir, &["--duration", "1s", "--output", spec]);
        assert!(!ok, "{spec}: refused: {out}");
        assert!(err.contains(key) && err.contains(what), "{spec}: {err}");
        assert!(
            !out.contains("ticks"),
            "{spec}: refused before the loop: {out}"
        );
    }
    // The platform profile's [output] tables are strict and checked too.
    let text = read(&root().join(PLATFORM));
    let bad = dir.join("with-output.toml");
    std::fs::write(
        &bad,
        format!("{text}\n[output.rig]\nkind = \"moog\"\nto = \"127.0.0.1:991\"\nwatchdog_ms = 1\n"),
    )
    .expect("write");
    let (ok, _, err) = run(
        &dir,
        &[
            "--duration",
            "1s",
            "--platform",
            bad.to_str().expect("utf8"),
        ],
    );
    assert!(!ok);
    assert!(err.contains("output.rig.watchdog_ms"), "{err}");
    drop(taken);
}

/// The stand-in itself (its self-test): valid sequences pass, and bad
/// packets, wrong sequences and each fault mode are caught.
#[test]
fn the_stand_in_catches_what_it_claims_to() {
    let o = Command::new("python3")
        .arg(common::peer("controller_standin_selftest.py"))
        .output()
        .expect("python3");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && out.trim_end().ends_with("ok"),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
