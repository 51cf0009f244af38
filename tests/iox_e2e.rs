//! iceoryx2 end to end, across processes: a Python subscriber (the official
//! binding, ctypes twin) receives every frame of a paced run, equal bit for
//! bit to the offline computation; `launchsim fire | abort | reset` are
//! acknowledged or rejected with the reason; and after `kill -9` of any
//! launchsim process the next one cleans up and works.

mod common;

use std::process::Stdio;
use std::time::Duration;

use common::*;

fn client(prefix: &str, args: &[&str]) -> (Option<i32>, String, String) {
    let o = launchsim()
        .args(args)
        .env("LAUNCHSIM_IOX_PREFIX", prefix)
        .output()
        .expect("client runs");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_python_subscriber_receives_every_frame_bit_for_bit() {
    let prefix = iox_prefix("pyframes");
    let dir = temp_dir("pyframes");
    let out = dir.join("frames.hex");
    let mut py = python();
    py.arg(peer("iox_frames.py"))
        .arg(&out)
        .arg("2000")
        .arg("3")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut py = spawn(py);
    // The loop starts once the subscriber is there: it sees tick 0 on
    // (without the wait a busy machine can start Python after the history's
    // 256 frames have gone by).
    let mut drv = spawn(iox_driver(
        &prefix,
        "2s",
        &[
            "--fire-at",
            "0.5s",
            "--engage-at",
            "0s",
            "--wait-subscribers",
            "1",
        ],
    ));
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "driver: {dout}{derr}");
    let (ok, pout, perr) = output(py.take());
    assert!(ok, "python: {pout}{perr}");
    let got = frames_from_hex(&read(&out));
    let want = common::offline_mfu_run(
        1999,
        &[
            (500, rt_core::CommandKind::Fire),
            (0, rt_core::CommandKind::Engage),
        ],
    );
    // The platform moved: engaging from park, its setpoints in the frames.
    assert_eq!(got[1000].platform.state, 1, "engaging at 1 s");
    assert!(got[1000].platform.position_m[2] > got[0].platform.position_m[2] + 0.01);
    assert_eq!(got.len(), want.len(), "{pout}");
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(
            g.deterministic_bytes(),
            w.deterministic_bytes(),
            "tick {}",
            w.tick
        );
        assert!(g.wall_time_ns > 0);
    }
    assert_eq!(got[1999].shot_index, 1);
}

#[test]
fn a_python_subscriber_receives_the_round_events_of_a_salvo_as_recorded() {
    let prefix = iox_prefix("pyrounds");
    let dir = temp_dir("pyrounds");
    let out = dir.join("rounds.txt");
    let mut py = python();
    py.arg(peer("iox_events.py"))
        .arg(&out)
        .arg("5")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut py = spawn(py);
    let rec_dir = dir.join("rec");
    let mut drv = spawn(iox_driver(
        &prefix,
        "2s",
        &[
            "--profile",
            "bm21",
            "--fire-at",
            "0.4s",
            "--fire-at",
            "0.9s",
            "--record-dir",
            rec_dir.to_str().expect("utf8"),
        ],
    ));
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "driver: {dout}{derr}");
    assert!(
        dout.contains("flights: 2 rounds flown off the loop, 0 not taken"),
        "{dout}"
    );
    let (ok, pout, perr) = output(py.take());
    assert!(ok, "python: {pout}{perr}");
    let got: Vec<String> = read(&out).lines().map(String::from).collect();
    // What the recording holds, through launchsim's own reader.
    let rec = recordings::reader::read_file(&one_file(&rec_dir)).expect("read");
    let want: Vec<String> = round_lines(&rec.events);
    assert_eq!(got, want);
    // Two exits, then (flown off the loop, some ms later) their impacts;
    // an exit always precedes its impact.
    assert_eq!(got.len(), 4, "{got:?}");
    let kinds: Vec<&str> = got
        .iter()
        .map(|l| l.split(' ').nth(1).expect("kind"))
        .collect();
    let first_impact = kinds.iter().position(|k| *k == "11").expect("an impact");
    assert!(kinds[..first_impact].contains(&"10"));
}

#[test]
fn an_ags17_burst_fired_by_a_client_reaches_a_python_subscriber_as_recorded() {
    let prefix = iox_prefix("agsburst");
    let dir = temp_dir("agsburst");
    let out = dir.join("rounds.txt");
    let mut py = python();
    py.arg(peer("iox_events.py"))
        .arg(&out)
        .arg("8")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut py = spawn(py);
    let rec_dir = dir.join("rec");
    let mut drv = spawn(iox_driver(
        &prefix,
        "6s",
        &[
            "--profile",
            "ags17",
            "--record-dir",
            rec_dir.to_str().expect("utf8"),
        ],
    ));
    wait_for_driver(&prefix);
    // A burst of 3 from the console: the trigger held for three rounds.
    let (code, cout, err) = client(&prefix, &["fire", "--program", "burst-3"]);
    assert_eq!(code, Some(0), "{cout}{err}");
    assert!(cout.contains("3 shots scheduled"), "{cout}");
    // A long burst, released by abort after about three cycles.
    std::thread::sleep(std::time::Duration::from_millis(800));
    let (code, cout, err) = client(&prefix, &["fire", "--program", "burst-10"]);
    assert_eq!(code, Some(0), "{cout}{err}");
    std::thread::sleep(std::time::Duration::from_millis(300));
    let (code, cout, err) = client(&prefix, &["abort"]);
    assert_eq!(code, Some(0), "{cout}{err}");
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "driver: {dout}{derr}");
    let (ok, pout, perr) = output(py.take());
    assert!(ok, "python: {pout}{perr}");
    let got: Vec<String> = read(&out).lines().map(String::from).collect();
    let rec = recordings::reader::read_file(&one_file(&rec_dir)).expect("read");
    assert_eq!(got, round_lines(&rec.events));
    // Three rounds, then the long burst cut short: fewer than ten more.
    let exits = rec.events.iter().filter(|e| e.kind == 10).count();
    assert!((4..13).contains(&exits), "{exits} exits: {dout}");
    for e in rec.events.iter().filter(|e| e.kind == 10) {
        assert!((e.muzzle_velocity_m_s - 183.1).abs() < 2.0, "{e:?}");
        assert!(e.peak_pressure_pa > 100e6, "{e:?}");
    }
    // And the recording re-simulates bit for bit, every round included.
    let r = resim_ok(&one_file(&rec_dir));
    assert!(
        r.contains(&format!("and {exits} round exits identical")),
        "{r}"
    );
}

#[test]
fn a_client_fires_a_profile_program_at_its_own_laying() {
    let prefix = iox_prefix("laid");
    let dir = temp_dir("laid");
    let rec_dir = dir.join("rec");
    // Long enough that the program fits after a slow start.
    let mut drv = spawn(iox_driver(
        &prefix,
        "8s",
        &[
            "--profile",
            "bm21",
            "--record-dir",
            rec_dir.to_str().expect("utf8"),
        ],
    ));
    wait_for_driver(&prefix);
    // The sender's elevation is checked against the program's laying.
    let (code, _, err) = client(
        &prefix,
        &["fire", "--program", "five-far", "--elevation", "25"],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("laid at 45.00°"), "{err}");
    let (code, out, err) = client(
        &prefix,
        &["fire", "--program", "five-far", "--elevation", "45"],
    );
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("5 shots scheduled"), "{out}");
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "driver: {dout}{derr}");
    let rec = recordings::reader::read_file(&one_file(&rec_dir)).expect("read");
    let impacts: Vec<_> = rec.events.iter().filter(|e| e.kind == 11).collect();
    assert!(!impacts.is_empty(), "{dout}");
    for e in impacts {
        assert!((e.elevation_rad.to_degrees() - 45.0).abs() < 0.3, "{e:?}");
        assert!(e.traverse_rad.to_degrees().abs() < 0.3, "{e:?}");
    }
}

#[test]
fn a_subscriber_lagging_by_more_than_100_ms_loses_nothing() {
    let prefix = iox_prefix("lag");
    let dir = temp_dir("lag");
    let out = dir.join("frames.hex");
    let mut py = python();
    // Drains only every 150 ms: up to 150 frames wait in its buffer.
    py.arg(peer("iox_frames.py"))
        .arg(&out)
        .arg("1000000")
        .arg("3")
        .arg("0.15")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut py = spawn(py);
    let mut drv = spawn(iox_driver(&prefix, "2s", &["--wait-subscribers", "1"]));
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "driver: {dout}{derr}");
    let (ok, pout, perr) = output(py.take());
    assert!(ok, "python: {pout}{perr}");
    let got = frames_from_hex(&read(&out));
    let ticks: Vec<u64> = got.iter().map(|f| f.tick).collect();
    // Every frame from the first (the loop waited for it) to the last,
    // though it drained only every 150 ms.
    assert_eq!(ticks, (0..2000).collect::<Vec<u64>>(), "{pout}");
}

#[test]
fn commands_are_acknowledged_or_rejected_with_the_reason() {
    let prefix = iox_prefix("commands");
    let mut drv = spawn(iox_driver(&prefix, "8s", &[]));
    wait_for_driver(&prefix);
    let (code, out, err) = client(&prefix, &["fire"]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.starts_with("fire: launch at"), "{out}");
    let (code, out, err) = client(&prefix, &["fire", "--at", "7s"]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("scheduled for 7s (tick 7000)"), "{out}");
    let (code, out, err) = client(&prefix, &["fire", "--program", "pair"]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("2 shots scheduled"), "{out}");
    let program = temp_dir("commands").join("burst.toml");
    std::fs::write(
        &program,
        "name = \"burst-3\"\nshots = 3\ninterval = \"0.25s\"\n",
    )
    .expect("write");
    let (code, out, err) = client(
        &prefix,
        &[
            "fire",
            "--after",
            "0.5s",
            "--program",
            program.to_str().expect("utf8"),
        ],
    );
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("3 shots scheduled"), "{out}");
    let (code, _, err) = client(&prefix, &["fire", "--at", "0.001s"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("in the past"), "{err}");
    let (code, _, err) = client(&prefix, &["fire", "--at", "30s"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("after the run's end"), "{err}");
    let (code, _, err) = client(&prefix, &["fire", "--program", "salvo-99"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("unknown program 'salvo-99'"), "{err}");
    let (code, _, err) = client(&prefix, &["fire", "--elevation", "NaN"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("elevation is NaN"), "{err}");
    let (code, out, err) = client(&prefix, &["abort"]);
    assert_eq!(code, Some(0), "{out}{err}");
    let (code, out, err) = client(&prefix, &["reset"]);
    assert_eq!(code, Some(0), "{out}{err}");
    // An echo sees the launch of the first fire in the frames' shot counter.
    let (code, out, err) = client(&prefix, &["echo", "--count", "10", "--every", "1"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("10 frames, 0 gap(s)"), "{err}");
    drop(out);
    let mut c = drv.take();
    let _ = c.kill();
    let _ = c.wait();
}

#[test]
fn without_a_driver_clients_exit_3_naming_the_problem() {
    let prefix = iox_prefix("nodriver");
    for args in [&["fire"][..], &["abort"], &["echo", "--timeout", "200ms"]] {
        let (code, _, err) = client(&prefix, args);
        assert_eq!(code, Some(3), "{args:?}: {err}");
        assert!(err.contains("no launchsim driver is running"), "{err}");
    }
}

#[test]
fn after_kill_9_the_next_process_cleans_up_and_works() {
    let prefix = iox_prefix("kill9");
    // A driver and a subscriber, both killed with SIGKILL.
    let mut drv = spawn(iox_driver(&prefix, "60s", &[]));
    wait_for_driver(&prefix);
    let mut echo = launchsim();
    echo.args(["echo", "--every", "1000000"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .stdout(Stdio::null());
    let mut echo = spawn(echo);
    std::thread::sleep(Duration::from_millis(300));
    for g in [&mut echo, &mut drv] {
        let mut c = g.take();
        // Child::kill sends SIGKILL.
        c.kill().expect("kill -9");
        let _ = c.wait();
    }
    // The next driver starts on the stale services and serves commands.
    let mut drv = spawn(iox_driver(&prefix, "60s", &[]));
    wait_for_driver(&prefix);
    let (code, out, err) = client(&prefix, &["fire"]);
    assert_eq!(code, Some(0), "{out}{err}");
    // Killing a client while it holds the services does not disturb the driver.
    let mut echo2 = launchsim();
    echo2
        .args(["echo", "--every", "1000000"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .stdout(Stdio::null());
    let mut echo2 = spawn(echo2);
    std::thread::sleep(Duration::from_millis(300));
    let mut c = echo2.take();
    c.kill().expect("kill -9");
    let _ = c.wait();
    let (code, _, err) = client(&prefix, &["echo", "--count", "100", "--every", "1000"]);
    assert_eq!(code, Some(0), "{err}");
    // Stop this driver with SIGTERM: it ends cleanly and reports.
    let c = drv.take();
    // SAFETY: plain kill(2) on our own child.
    unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
    let o = c.wait_with_output().expect("wait");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("stopped by signal"), "{out}");
}

#[test]
fn a_client_switches_the_ww4_isolation_live_and_the_recording_resimulates_across_it() {
    let prefix = iox_prefix("isolation");
    let dir = temp_dir("isolation");
    let rec_dir = dir.join("rec");
    let mut drv = spawn(iox_driver(
        &prefix,
        "4s",
        &[
            "--profile",
            "ww4",
            "--record-dir",
            rec_dir.to_str().expect("utf8"),
            "--fire-at",
            "0.5s",
            "--fire-at",
            "3s",
        ],
    ));
    wait_for_driver(&prefix);
    // Active mounts with new gains from 2 s: acknowledged when applied.
    let (code, out, err) = client(
        &prefix,
        &[
            "set-isolation",
            "active",
            "--gains",
            "-1,-0.7",
            "--at",
            "2s",
        ],
    );
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(
        out.contains("set-isolation") && out.contains("scheduled for 2s"),
        "{out}"
    );
    // A gain that makes the loop unstable is refused with the reason, as is
    // an unknown mode.
    let (code, _, err) = client(&prefix, &["set-isolation", "active", "--gains", "-1,1.5"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("unstable") && err.contains("k_s2 1.5/1.5"),
        "{err}"
    );
    // So is one that passes the linearisation but cycles once the servos
    // saturate (issue 29: k_s2 = −3 left the platform swinging ±51 mm).
    let (code, _, err) = client(&prefix, &["set-isolation", "active", "--gains", "-1,-3"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("k_s2 -3/-3 cycles") && err.contains("servo rate-limited"),
        "{err}"
    );
    let (code, _, err) = client(&prefix, &["set-isolation", "hybrid"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("isolation mode 'hybrid'"), "{err}");
    let (ok, out, err) = output(drv.take());
    assert!(ok, "{out}{err}");
    let file = one_file(&rec_dir);
    let out = resim_ok(&file);
    assert!(
        out.contains("4000 recorded frames") && out.contains("2 round impacts identical"),
        "{out}"
    );
    let rec = recordings::reader::read_file(&file).expect("read");
    let applied: Vec<_> = rec
        .events
        .iter()
        .filter(|e| {
            e.kind == 2 && e.command_kind as u32 == bridges::wire::command_kind::SET_ISOLATION
        })
        .collect();
    assert_eq!(applied.len(), 1, "{:?}", rec.events);
    let e = applied[0];
    assert_eq!((e.tick, e.count, e.shot), (2000, 1, 1), "{e:?}");
    assert_eq!(
        [e.elevation_rad, e.traverse_rad, e.range_m, e.deviation_m],
        [-1.0, -1.0, -0.7, -0.7]
    );
    assert!(
        e.text
            .contains("isolation active, k_s1 -1/-1, k_s2 -0.7/-0.7"),
        "{}",
        e.text
    );
}

#[test]
fn a_run_waiting_for_subscribers_that_never_come_stops_before_its_loop() {
    let prefix = iox_prefix("waitnone");
    let o = iox_driver(
        &prefix,
        "1s",
        &[
            "--no-record",
            "--wait-subscribers",
            "1",
            "--wait-timeout",
            "300ms",
        ],
    )
    .output()
    .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--wait-subscribers 1: 0 subscriber(s) on launchsim/motion after 0.3 s"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // Nothing ran: no loop summary.
    assert!(
        !String::from_utf8_lossy(&o.stdout).contains("ticks"),
        "{err}"
    );
    // SIGTERM while it waits: it stops, saying so, before the loop.
    let mut c = iox_driver(&prefix, "1s", &["--no-record", "--wait-subscribers", "1"]);
    c.stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    let mut child = c.spawn().expect("runs");
    // Once it says it waits (its signal handler is in place by then).
    let mut said = String::new();
    let mut lines = std::io::BufRead::lines(std::io::BufReader::new(
        child.stdout.take().expect("stdout"),
    ));
    while !said.contains("waiting for 1 subscriber") {
        match lines.next() {
            Some(Ok(l)) => said.push_str(&(l + "\n")),
            _ => {
                let o = child.wait_with_output().expect("ends");
                panic!(
                    "ended before waiting: {said}{}",
                    String::from_utf8_lossy(&o.stderr)
                )
            }
        }
    }
    // SAFETY: kill(2) with the pid of a child this test started.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let o = child.wait_with_output().expect("ends");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("stopped by a signal while waiting"), "{err}");
    // Without iceoryx2 there is nothing to wait for: refused.
    let o = iox_driver(&prefix, "1s", &["--no-iceoryx", "--wait-subscribers", "1"])
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("not with --no-iceoryx"), "{err}");
}
