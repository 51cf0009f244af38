//! Faults a driver that runs all day must survive (issue 16), each against
//! the real binary: iceoryx2 subscribers that never read or die with SIGKILL,
//! a recording directory that cannot be written, SIGTERM and SIGINT, and a
//! second driver on the same iceoryx2 domain.

mod common;

use std::process::{Command, Stdio};
use std::time::Duration;

use common::*;

fn signal(c: &std::process::Child, sig: i32) {
    // SAFETY: plain kill(2) on our own child.
    unsafe { libc::kill(c.id() as i32, sig) };
}

fn echo(prefix: &str) -> Command {
    let mut e = launchsim();
    e.args(["echo", "--every", "1000000", "--timeout", "5s"])
        .env("LAUNCHSIM_IOX_PREFIX", prefix)
        .stdout(Stdio::null());
    e
}

/// The iceoryx2 nodes of `prefix` as (name, alive), through the iceoryx2
/// crate's own node list (what `iox2 node list` shows).
fn nodes(prefix: &str) -> Vec<(String, bool)> {
    use iceoryx2::node::NodeView;
    use iceoryx2::prelude::*;
    let mut config = iceoryx2::config::Config::global_config().clone();
    config.global.prefix = FileName::new(prefix.as_bytes()).expect("prefix");
    let mut out = Vec::new();
    Node::<ipc::Service>::list(&config, |state| {
        match state {
            NodeState::Alive(v) => out.push((
                v.details()
                    .as_ref()
                    .map_or(String::new(), |d| d.name().to_string()),
                true,
            )),
            NodeState::Dead(v) => out.push((
                v.details()
                    .as_ref()
                    .map_or(String::new(), |d| d.name().to_string()),
                false,
            )),
            _ => {}
        }
        CallbackProgression::Continue
    })
    .expect("node list");
    out
}

#[test]
fn subscribers_that_never_read_or_die_do_not_disturb_the_driver() {
    let prefix = iox_prefix("faults_sub");
    let mut drv = spawn(iox_driver(&prefix, "10s", &["--no-record"]));
    wait_for_driver(&prefix);
    // One subscriber stopped (SIGSTOP: it never reads again), one that runs
    // on, one killed with SIGKILL while the driver sends to it.
    let mut stuck = spawn(echo(&prefix));
    let mut reader = spawn(echo(&prefix));
    let mut victim = spawn(echo(&prefix));
    std::thread::sleep(Duration::from_millis(800));
    signal(stuck.0.as_ref().expect("child"), libc::SIGSTOP);
    let victim_name = format!("launchsim-echo-{}", victim.0.as_ref().expect("child").id());
    std::thread::sleep(Duration::from_millis(1500));
    let mut v = victim.take();
    v.kill().expect("SIGKILL");
    let _ = v.wait();
    assert!(
        nodes(&prefix)
            .iter()
            .any(|(n, alive)| n == &victim_name && !alive),
        "the killed subscriber's node is listed dead until someone cleans up"
    );
    std::thread::sleep(Duration::from_millis(1000));
    // A new subscriber connects; creating its node reclaims the dead one's
    // resources (iceoryx2's dead-node cleanup).
    let o = launchsim()
        .args(["echo", "--count", "500", "--every", "1000000"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("echo");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("echo: 500 frames"), "{err}");
    assert!(
        !nodes(&prefix).iter().any(|(n, _)| n == &victim_name),
        "the dead node was reclaimed: {:?}",
        nodes(&prefix)
    );
    let (ok, out, derr) = output(drv.take());
    assert!(ok, "{out}{derr}");
    let ticks = out
        .lines()
        .find_map(|l| l.strip_prefix("  ticks "))
        .and_then(|l| l.split_whitespace().next())
        .expect("ticks line");
    assert!(
        out.contains(&format!(
            "iceoryx2: {ticks} frames sent by the motion thread"
        )) && out.contains("frame send failures 0"),
        "{out}"
    );
    assert!(out.contains("loop heap: 0 system allocations"), "{out}");
    // The subscriber that read all along saw every tick the loop ran.
    let (ok, _, rerr) = output(reader.take());
    assert!(ok, "{rerr}");
    assert!(rerr.contains("0 not dropped by the loop"), "{rerr}");
    let s = stuck.take();
    signal(&s, libc::SIGCONT);
    drop(Guard(Some(s)));
}

#[test]
fn sigterm_and_sigint_park_the_platform_and_close_a_complete_file() {
    for (name, sig) in [("term", libc::SIGTERM), ("int", libc::SIGINT)] {
        let prefix = iox_prefix(&format!("faults_sig{name}"));
        let rec = temp_dir(&format!("faults-sig{name}"));
        let mut drv = spawn(iox_driver(
            &prefix,
            "60s",
            &[
                "--engage-at",
                "0s",
                "--fire-at",
                "2.5s",
                "--record-dir",
                rec.to_str().expect("utf8"),
            ],
        ));
        wait_for_driver(&prefix);
        // Engaged (2 s ramp), mid-launch.
        std::thread::sleep(Duration::from_millis(2800));
        let c = drv.take();
        signal(&c, sig);
        let (ok, out, err) = output(c);
        assert!(ok, "{name}: {out}{err}");
        assert!(out.contains("stopped by signal at tick"), "{name}: {out}");
        assert!(out.contains("platform parked: park took"), "{name}: {out}");
        assert!(out.contains("parked at the end"), "{name}: {out}");
        // The file has its summary (the indexed reader opens it) and
        // re-simulates bit for bit, the park included.
        let file = one_file(&rec);
        let o = python()
            .arg(peer("mcap_count.py"))
            .arg("indexed")
            .arg(&file)
            .output()
            .expect("python");
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let text = resim_ok(&file);
        assert!(text.contains("identical to the re-simulation"), "{text}");
    }
}

#[test]
fn a_recording_directory_that_cannot_be_written_is_refused_before_the_loop_starts() {
    let dir = temp_dir("faults-unwritable");
    let not_a_dir = dir.join("plain-file");
    std::fs::write(&not_a_dir, b"x").expect("write");
    let bad = not_a_dir.join("recordings");
    let prefix = iox_prefix("faults_unwritable");
    let o = iox_driver(
        &prefix,
        "2s",
        &["--record-dir", bad.to_str().expect("utf8")],
    )
    .output()
    .expect("run");
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(
        err.contains(bad.to_str().expect("utf8")) && !err.contains("panicked"),
        "the error names the directory: {err}"
    );
    assert!(!out.contains("  ticks "), "the loop did not start: {out}");
    // Without recording, only when asked.
    let o = iox_driver(&prefix, "1s", &["--no-record"])
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_second_driver_on_the_same_iceoryx2_domain_refuses_with_a_clear_message() {
    let prefix = iox_prefix("faults_twice");
    let mut first = spawn(iox_driver(&prefix, "20s", &["--no-record"]));
    wait_for_driver(&prefix);
    let o = iox_driver(&prefix, "2s", &["--no-record"])
        .output()
        .expect("second driver");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("another launchsim driver") && err.contains(&prefix),
        "{err}"
    );
    // The first runs on and answers.
    let o = launchsim()
        .args(["fire"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("fire");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = first.take();
    signal(&c, libc::SIGTERM);
    let (ok, out, _) = output(c);
    assert!(ok, "{out}");
}

#[test]
fn a_refused_real_time_setting_is_named_with_the_unit_setting_that_grants_it() {
    // As an unprivileged user (root drops to nobody: no CAP_SYS_NICE, the
    // default RLIMIT_RTPRIO 0 and RLIMIT_MEMLOCK, /dev/cpu_dma_latency root's).
    let bin = env!("CARGO_BIN_EXE_launchsim");
    let args = [
        "run",
        "--no-ros",
        "--no-iceoryx",
        "--no-record",
        "--duration",
        "0.3s",
    ];
    // SAFETY: geteuid has no preconditions.
    let o = if unsafe { libc::geteuid() } == 0 {
        Command::new("setpriv")
            .args(["--reuid", "65534", "--regid", "65534", "--clear-groups"])
            .arg(bin)
            .args(args)
            .output()
    } else {
        Command::new(bin).args(args).output()
    }
    .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for (measure, remedy) in [
        ("SCHED_FIFO priority 80", "LimitRTPRIO="),
        ("mlockall", "LimitMEMLOCK=infinity"),
        ("cpu_dma_latency", "udev rule"),
    ] {
        assert!(
            err.contains(measure) && err.contains(remedy),
            "{measure} / {remedy}: {err}"
        );
    }
}

#[test]
fn a_process_of_another_user_cannot_command_the_driver() {
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        // Switching to another user needs root; CI runs the tests as root.
        eprintln!("not root: cannot run a client as another user here");
        return;
    }
    let prefix = iox_prefix("faults_user");
    let mut drv = spawn(iox_driver(&prefix, "20s", &["--no-record"]));
    wait_for_driver(&prefix);
    let o = Command::new("setpriv")
        .args(["--reuid", "65534", "--regid", "65534", "--clear-groups"])
        .arg(env!("CARGO_BIN_EXE_launchsim"))
        .args(["fire", "--timeout", "1s"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("setpriv");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("to its own user alone"), "{err}");
    // The driver's own user commands it.
    let o = launchsim()
        .args(["fire"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("fire");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = drv.take();
    signal(&c, libc::SIGTERM);
    let (ok, out, _) = output(c);
    assert!(ok, "{out}");
    assert!(out.contains("commands: 1 received"), "{out}");
}
