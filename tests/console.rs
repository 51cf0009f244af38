//! `launchsim console` in a real terminal: tmux runs it (its own server
//! socket per test), `send-keys` presses the operator's keys and
//! `capture-pane` reads the screen; `launchsim events` beside it is the
//! driver's own account of what the keys did.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{Guard, iox_driver, iox_prefix, launchsim, spawn, wait_for_driver};

/// A tmux server of one test, killed when dropped.
struct Tmux {
    socket: String,
}

impl Tmux {
    /// Starts `launchsim console` in domain `prefix` on a `w`×`h` terminal.
    fn console(test: &str, prefix: &str, w: u16, h: u16) -> Self {
        let t = Self {
            socket: format!("lsconsole_{test}_{}", std::process::id()),
        };
        let cmd = format!(
            "env LAUNCHSIM_IOX_PREFIX={prefix} {} console",
            env!("CARGO_BIN_EXE_launchsim")
        );
        let st = t
            .tmux()
            .args(["new-session", "-d", "-s", "c", "-x", &w.to_string()])
            .args(["-y", &h.to_string(), &cmd])
            .status()
            .expect("tmux runs (scripts/system-deps installs it)");
        assert!(st.success(), "tmux new-session");
        t
    }

    fn tmux(&self) -> Command {
        let mut c = Command::new("tmux");
        c.args(["-L", &self.socket, "-f", "/dev/null"]);
        c.env_remove("TMUX");
        c
    }

    fn screen(&self) -> String {
        let o = self
            .tmux()
            .args(["capture-pane", "-p", "-t", "c"])
            .output()
            .expect("capture-pane");
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    fn keys(&self, keys: &[&str]) {
        let st = self
            .tmux()
            .args(["send-keys", "-t", "c"])
            .args(keys)
            .status()
            .expect("send-keys");
        assert!(st.success());
    }

    /// Waits until the screen shows `what`; the last screen in the panic.
    fn wait_for(&self, what: &str, limit: Duration) -> String {
        let t0 = Instant::now();
        loop {
            let s = self.screen();
            if s.contains(what) {
                return s;
            }
            assert!(
                t0.elapsed() < limit,
                "the console never showed {what:?}; its screen:\n{s}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self
            .tmux()
            .arg("kill-server")
            .stderr(Stdio::null())
            .status();
    }
}

/// Ctrl-C to the driver: it parks and ends cleanly.
fn interrupt(driver: &mut Guard) {
    if let Some(c) = driver.0.as_mut() {
        // SAFETY: kill(2) with the pid of a child this test started.
        unsafe { libc::kill(c.id() as i32, libc::SIGINT) };
    }
}

fn events_witness(prefix: &str) -> Guard {
    let mut c = launchsim();
    c.args(["events", "--idle", "60s"])
        .env("LAUNCHSIM_IOX_PREFIX", prefix);
    spawn(c)
}

#[test]
fn keys_engage_fire_and_e_stop_the_driver_and_a_refusal_shows_its_reason() {
    let prefix = iox_prefix("console_keys");
    let mut driver = spawn(iox_driver(
        &prefix,
        "40s",
        &["--no-foxglove", "--no-record"],
    ));
    wait_for_driver(&prefix);
    let mut witness = events_witness(&prefix);
    let t = Tmux::console("keys", &prefix, 110, 32);
    t.wait_for("platform parked", Duration::from_secs(10));
    // The status (once a second) names the model and the loop's figures.
    let s = t.wait_for("launchsim console · mfu", Duration::from_secs(5));
    assert!(s.contains("SPACE = E-STOP"), "{s}");
    assert!(s.contains("wake-up p50"), "{s}");
    t.keys(&["e"]);
    t.wait_for("platform active", Duration::from_secs(15));
    t.keys(&["f"]);
    let s = t.wait_for("fire: applied", Duration::from_secs(5));
    assert!(s.contains("engage: applied"), "{s}");
    t.keys(&["Space"]);
    t.wait_for("e-stop: applied", Duration::from_secs(5));
    // Engage is refused until the e-stop has parked the platform.
    t.keys(&["e"]);
    let s = t.wait_for("engage: rejected", Duration::from_secs(5));
    assert!(s.contains("engage once parked"), "{s}");
    t.wait_for("platform parked", Duration::from_secs(15));
    // The program picker fires a program of the profile.
    t.keys(&["p"]);
    t.wait_for("ripple-4", Duration::from_secs(5));
    t.keys(&["Down", "Enter"]);
    t.wait_for(
        "program ripple-4: 4 shots scheduled",
        Duration::from_secs(5),
    );
    t.keys(&["q"]);
    interrupt(&mut driver);
    let (_, out, _) = common::output(driver.take());
    assert!(out.contains("parked"), "{out}");
    let (_, events, _) = common::output(witness.take());
    let applied = |what: &str| {
        events
            .lines()
            .any(|l| l.contains(" applied ") && l.contains(what))
    };
    assert!(applied("engage"), "{events}");
    assert!(applied("fire"), "{events}");
    assert!(applied("estop") || applied("e-stop"), "{events}");
    assert!(
        events
            .lines()
            .any(|l| l.contains("rejected") && l.contains("engage")),
        "{events}"
    );
}

#[test]
fn without_a_driver_it_says_so_and_finds_one_that_starts_and_stops() {
    let prefix = iox_prefix("console_nodriver");
    let t = Tmux::console("nodriver", &prefix, 100, 30);
    let s = t.wait_for("· no driver: ", Duration::from_secs(10));
    assert!(s.contains("no launchsim driver is running"), "{s}");
    // A key without a driver is refused on the screen, not lost silently.
    t.keys(&["f"]);
    t.wait_for("fire: not sent: no driver", Duration::from_secs(5));
    let mut driver = spawn(iox_driver(&prefix, "6s", &["--no-foxglove", "--no-record"]));
    t.wait_for("platform parked", Duration::from_secs(20));
    let (ok, out, err) = common::output(driver.take());
    assert!(ok, "{out}{err}");
    // The state line (after the title's "·"): the stop noticed, then the
    // services gone.
    let s = t.wait_for("· no driver: ", Duration::from_secs(10));
    assert!(!s.contains("platform parked"), "{s}");
    let mut again = spawn(iox_driver(&prefix, "4s", &["--no-foxglove", "--no-record"]));
    t.wait_for("platform parked", Duration::from_secs(20));
    let _ = common::output(again.take());
}

#[test]
fn a_terminal_of_20_by_8_says_it_is_too_small_and_keeps_the_e_stop() {
    let prefix = iox_prefix("console_small");
    let mut driver = spawn(iox_driver(
        &prefix,
        "30s",
        &["--no-foxglove", "--no-record"],
    ));
    wait_for_driver(&prefix);
    let mut witness = events_witness(&prefix);
    let t = Tmux::console("small", &prefix, 20, 8);
    let s = t.wait_for("E-STOP", Duration::from_secs(10));
    t.wait_for("too small", Duration::from_secs(5));
    assert!(s.lines().all(|l| l.chars().count() <= 20), "{s}");
    t.keys(&["e"]);
    std::thread::sleep(Duration::from_millis(1500));
    t.keys(&["Space"]);
    std::thread::sleep(Duration::from_millis(1500));
    t.keys(&["q"]);
    interrupt(&mut driver);
    let _ = common::output(driver.take());
    let (_, events, _) = common::output(witness.take());
    assert!(
        events
            .lines()
            .any(|l| l.contains(" applied ") && l.contains("estop")),
        "{events}"
    );
}

#[test]
fn without_a_terminal_it_refuses_with_the_reason() {
    let o = launchsim()
        .arg("console")
        .stdin(Stdio::null())
        .output()
        .expect("runs");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("needs a terminal"), "{err}");
}
