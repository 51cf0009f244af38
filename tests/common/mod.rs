//! Helpers shared by the end-to-end tests: the launchsim binary, the Python
//! of the project's venv (scripts/python-env), isolated iceoryx2 domains
//! and ROS 2 domains per test, and the guard that DDS runs only inside a
//! loopback-only network namespace.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The launchsim binary; recordings of its runs go to a temporary data
/// directory of this test process, not the user's.
pub fn launchsim() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_launchsim"));
    c.env(
        "XDG_DATA_HOME",
        std::env::temp_dir().join(format!("launchsim-data-{}", std::process::id())),
    );
    c
}

/// The venv's Python (LAUNCHSIM_PYTHON overrides). Panics with the fix when absent.
pub fn python() -> Command {
    let p = std::env::var("LAUNCHSIM_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root().join(".venv/bin/python"));
    assert!(
        p.exists(),
        "{} does not exist: run scripts/python-env (scripts/test does) to install the Python peers",
        p.display()
    );
    let mut c = Command::new(p);
    c.env("PYTHONPATH", root().join("bridges/python"));
    c.env("PYTHONUNBUFFERED", "1");
    c
}

/// A peer script of tests/peers.
pub fn peer(name: &str) -> PathBuf {
    root().join("tests/peers").join(name)
}

/// An iceoryx2 domain prefix of this test alone.
pub fn iox_prefix(test: &str) -> String {
    format!("lstest_{}_{}_", test, std::process::id())
}

/// A ROS domain id for this test (distinct per test name within a run).
pub fn ros_domain(test: &str) -> u16 {
    let h = test
        .bytes()
        .fold(0u32, |a, b| a.wrapping_mul(31).wrapping_add(b as u32));
    (h % 200 + 10) as u16
}

/// Fails unless this process has no network interface but loopback: every
/// DDS participant must stay inside the namespace of scripts/netns-run.
pub fn assert_loopback_only_namespace() {
    // /proc/self/net/dev lists the interfaces of this process's namespace
    // (/sys/class/net may still show the host's).
    let dev = std::fs::read_to_string("/proc/self/net/dev").expect("/proc/self/net/dev");
    let names: Vec<String> = dev
        .lines()
        .skip(2)
        .filter_map(|l| l.split(':').next().map(|n| n.trim().to_string()))
        .collect();
    assert!(
        names.iter().all(|n| n == "lo"),
        "this test starts DDS participants and must run inside a loopback-only \
         network namespace (scripts/netns-run, as scripts/test does); interfaces here: {names:?}"
    );
}

/// A temporary directory of this test.
pub fn temp_dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("launchsim-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A child that is killed when dropped.
pub struct Guard(pub Option<Child>);

impl Drop for Guard {
    fn drop(&mut self) {
        if let Some(c) = self.0.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Guard {
    /// Takes the child out (to wait for it).
    pub fn take(&mut self) -> Child {
        self.0.take().expect("child")
    }
}

/// Starts a command with piped stdout/stderr.
pub fn spawn(mut c: Command) -> Guard {
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    Guard(Some(c.spawn().expect("spawn")))
}

/// Waits until `f` holds, polling, or panics after `limit` with `what`.
pub fn wait_until(limit: Duration, what: &str, mut f: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !f() {
        assert!(t0.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for `launchsim echo` to see frames of the driver in domain `prefix`.
pub fn wait_for_driver(prefix: &str) {
    wait_until(
        Duration::from_secs(20),
        "the driver's motion service",
        || {
            launchsim()
                .args(["echo", "--count", "1", "--timeout", "200ms"])
                .env("LAUNCHSIM_IOX_PREFIX", prefix)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .map(|s| s.success())
                .unwrap_or(false)
        },
    );
}

/// Output of a finished child as text.
pub fn output(c: Child) -> (bool, String, String) {
    let o = c.wait_with_output().expect("wait");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Reads a file written by a peer.
pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Frames of the bundled MFU profile at 1 kHz computed offline with fires
/// at `fire_ticks` (ids 1, 2, … as `--fire-at` gives them), ticks 0..=last,
/// on the default platform (parked: a driver without `--engage-at`).
pub fn offline_mfu_frames(last: u64, fire_ticks: &[u64]) -> Vec<rt_core::MotionFrame> {
    let commands: Vec<(u64, rt_core::CommandKind)> = fire_ticks
        .iter()
        .map(|&t| (t, rt_core::CommandKind::Fire))
        .collect();
    offline_mfu_run(last, &commands)
}

/// As [`offline_mfu_frames`] with any command-line commands `(tick, kind)`
/// in the order the driver numbers them (by tick, then as given).
pub fn offline_mfu_run(
    last: u64,
    commands: &[(u64, rt_core::CommandKind)],
) -> Vec<rt_core::MotionFrame> {
    use rt_core::command::{Command, Handoff, When, command_queue};
    let motion_profiles::ModelProfile::Mfu(p) =
        motion_profiles::load("mfu").expect("profile").model
    else {
        panic!("the bundled mfu profile is an MFU")
    };
    let model = motion_profiles::mfu::MfuModel::new(&p, 1_000_000).expect("model");
    let cueing = default_cueing();
    let mut commands = commands.to_vec();
    commands.sort_by_key(|c| c.0);
    let (tx, rx) = command_queue(64);
    for (i, &(t, kind)) in commands.iter().enumerate() {
        tx.send(Command {
            kind,
            when: When::AtTick(t),
            id: i as u64 + 1,
        })
        .expect("room");
    }
    let mut exec = rt_core::Executive::new(model, last, Some(rx), Handoff::new(1024))
        .with_platform(cueing)
        .expect("platform");
    let mut out = Vec::new();
    exec.run_offline(0, &mut out);
    out
}

/// The cueing stage of the default platform at 1 kHz, parked.
pub fn default_cueing() -> rt_core::cueing::Cueing {
    let platform = motion_profiles::load_platform(motion_profiles::DEFAULT_PLATFORM, 1_000_000)
        .expect("platform");
    rt_core::cueing::Cueing::new(platform.config, 1_000_000).expect("cueing")
}

/// Parses the hex lines of tests/peers/iox_frames.py.
pub fn frames_from_hex(text: &str) -> Vec<rt_core::MotionFrame> {
    text.lines()
        .map(|l| {
            let bytes: Vec<u8> = (0..l.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&l[i..i + 2], 16).expect("hex"))
                .collect();
            assert_eq!(bytes.len(), std::mem::size_of::<rt_core::MotionFrame>());
            // SAFETY: MotionFrame is repr(C) plain old data of exactly these
            // bytes (layout checked in tests/layout.rs); read_unaligned copies.
            unsafe { std::ptr::read_unaligned(bytes.as_ptr() as *const rt_core::MotionFrame) }
        })
        .collect()
}

/// The one file in `dir` (asserting there is exactly one).
pub fn one_file(dir: &std::path::Path) -> std::path::PathBuf {
    let files: Vec<_> = std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    files[0].clone()
}

/// `launchsim run --no-ros --no-iceoryx --no-rt --max-late 10000 ARGS
/// --record-dir REC_DIR`, asserting success: the one recording it wrote.
pub fn record_quietly(rec_dir: &std::path::Path, args: &[&str]) -> std::path::PathBuf {
    let o = launchsim()
        .args([
            "run",
            "--no-ros",
            "--no-iceoryx",
            "--no-rt",
            "--max-late",
            "10000",
        ])
        .args(args)
        .args(["--record-dir", rec_dir.to_str().expect("utf8")])
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    one_file(rec_dir)
}

/// A recording's round events (ROUND_EXIT 10, ROUND_IMPACT 11) as
/// "round KIND SHOT TUBE TICK OFFSET_NS" and the f64 bits of elevation,
/// traverse, range, deviation, time of flight, muzzle velocity, peak
/// pressure and time in bore — the form the Python peers write.
pub fn round_lines(events: &[bridges::ros::msgs::LaunchEvent]) -> Vec<String> {
    events
        .iter()
        .filter(|e| e.kind == 10 || e.kind == 11)
        .map(|e| {
            let bits = [
                e.elevation_rad,
                e.traverse_rad,
                e.range_m,
                e.deviation_m,
                e.time_of_flight_s,
                e.muzzle_velocity_m_s,
                e.peak_pressure_pa,
                e.time_in_bore_s,
            ]
            .map(|v| v.to_bits().to_string());
            format!(
                "round {} {} {} {} {} {}",
                e.kind,
                e.shot,
                e.tube,
                e.tick,
                e.offset_ns,
                bits.join(" ")
            )
        })
        .collect()
}

/// `launchsim resim FILE`, asserting success: its stdout.
pub fn resim_ok(file: &std::path::Path) -> String {
    let o = launchsim().arg("resim").arg(file).output().expect("resim");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// `launchsim resim` of a copy of `file` with one bit flipped in the one
/// event holding the f64 `value`, asserting the copy found it once and
/// resim failed (exit 1): its stderr.
pub fn resim_tampered(file: &std::path::Path, value: f64) -> String {
    let bits = value.to_le_bytes();
    let tampered = file.with_extension("tampered.mcap");
    let mut hits = 0;
    recordings::reader::copy(file, &tampered, |topic, d| {
        if topic.ends_with("/events")
            && let Some(i) = d.windows(8).position(|w| w == bits)
        {
            d[i] ^= 1;
            hits += 1;
        }
    })
    .expect("copy");
    assert_eq!(hits, 1, "the value is in one event");
    let o = launchsim()
        .arg("resim")
        .arg(&tampered)
        .output()
        .expect("resim");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    err
}

/// `launchsim ARGS`: success, stdout, stderr.
pub fn run_cli(args: &[&str]) -> (bool, String, String) {
    let o = launchsim().args(args).output().expect("launchsim");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A bundled profile's text `base` with `from` replaced by `to` (which must
/// be there), written as `name` into the test's directory.
pub fn edited_profile(base: &str, test: &str, name: &str, from: &str, to: &str) -> PathBuf {
    assert!(base.contains(from), "fixture {from:?}");
    let p = temp_dir(test).join(name);
    std::fs::write(&p, base.replacen(from, to, 1)).expect("write");
    p
}

/// `sim` of the edited profile (see [`edited_profile`]), then `args`.
pub fn sim_edited(
    base: &str,
    test: &str,
    (name, from, to): (&str, &str, &str),
    args: &[&str],
) -> (bool, String, String) {
    let p = edited_profile(base, test, name, from, to);
    let mut all = vec!["sim", "--profile", p.to_str().expect("utf8")];
    all.extend_from_slice(args);
    run_cli(&all)
}

/// `sim` of an edited profile for 10 ms, refused: its stderr, which must
/// name the file and not be a panic.
pub fn refused_edit(base: &str, test: &str, edit: (&str, &str, &str)) -> String {
    let (ok, _, err) = sim_edited(base, test, edit, &["--duration", "10ms"]);
    assert!(!ok, "accepted: {err}");
    assert!(err.contains(edit.0) && !err.contains("panicked"), "{err}");
    err
}

/// The rows of `sim`'s rounds table, split on whitespace.
pub fn rounds_rows(out: &str) -> Vec<Vec<String>> {
    out.lines()
        .skip_while(|l| !l.starts_with("rounds ("))
        .skip(2)
        .take_while(|l| l.starts_with("  ") && !l.contains(':'))
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect()
}

/// `launchsim run --no-ros --no-rt --max-late 10000 --duration DURATION
/// EXTRA…` on the iceoryx2 domain `prefix`: a VM stall is caught up (up to
/// 10 s of late ticks) rather than dropped, so that a run has all its ticks.
pub fn iox_driver(prefix: &str, duration: &str, extra: &[&str]) -> Command {
    let mut c = launchsim();
    c.args([
        "run",
        "--no-ros",
        "--no-rt",
        "--max-late",
        "10000",
        "--duration",
        duration,
    ])
    .args(extra)
    .env("LAUNCHSIM_IOX_PREFIX", prefix);
    c
}

/// A UDP sink on 127.0.0.1 that reads and drops every datagram until it is
/// dropped: a controller that takes packets and never answers.
pub struct UdpSink {
    /// Its port.
    pub port: u16,
    draining: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl UdpSink {
    /// Binds an ephemeral port and starts draining it.
    pub fn start() -> Self {
        let sink = std::net::UdpSocket::bind("127.0.0.1:0").expect("a UDP sink");
        let port = sink.local_addr().expect("addr").port();
        sink.set_read_timeout(Some(Duration::from_millis(100)))
            .expect("timeout");
        let draining = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let d = draining.clone();
        let thread = std::thread::spawn(move || {
            let mut b = [0u8; 256];
            while d.load(std::sync::atomic::Ordering::Relaxed) {
                let _ = sink.recv(&mut b);
            }
        });
        Self {
            port,
            draining,
            thread: Some(thread),
        }
    }
}

impl Drop for UdpSink {
    fn drop(&mut self) {
        self.draining
            .store(false, std::sync::atomic::Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
