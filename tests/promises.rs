//! Promises that broke under hostile input (issue 29), each kept as the
//! case that broke it: `../shared/repro/` and the cases the issue names.

mod common;

use std::path::PathBuf;

fn fixture(case: &str, file: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(case)
        .join(file)
        .to_str()
        .expect("utf8")
        .to_string()
}

/// The bundled hexapod-6dof's usable stroke: `min_length_m +
/// stroke_margin_m`, `max_length_m − stroke_margin_m`.
const USABLE_M: (f64, f64) = (0.70986 + 0.005, 0.99336 - 0.005);

/// Every actuator length of a `sim --csv` file, per row.
fn lengths(csv: &str) -> Vec<[f64; 6]> {
    let mut rows = csv.lines();
    let head: Vec<&str> = rows.next().expect("a header").split(',').collect();
    let cols: Vec<usize> = (1..=6)
        .map(|i| {
            let name = format!("platform_actuator_length_m_{i}");
            head.iter()
                .position(|h| *h == name)
                .unwrap_or_else(|| panic!("no column {name}"))
        })
        .collect();
    rows.map(|r| {
        let f: Vec<&str> = r.split(',').collect();
        std::array::from_fn(|i| f[cols[i]].parse().expect("a length"))
    })
    .collect()
}

#[test]
fn a_park_after_a_launch_a_hundred_times_too_strong_stays_inside_the_usable_stroke() {
    // ../shared/repro/park-cuts-actuator-margin: the bundled mfu with its
    // pulse ×100 on hexapod-6dof; the park's descent took actuators 3 and 6
    // to 0.71409 m, 0.77 mm into the end-stop cushion, for 856 ticks.
    let dir = std::env::temp_dir().join(format!("launchsim-cushion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let csv = dir.join("out.csv");
    let o = common::launchsim()
        .args([
            "sim",
            "--profile",
            &fixture("park-cuts-actuator-margin", "profile.toml"),
            "--platform",
            "hexapod-6dof",
            "--duration",
            "17192514us",
            "--program-at",
            "same40@8627168us",
            "--engage-at",
            "1855667us",
            "--park-at",
            "11487677us",
            "--csv",
            csv.to_str().expect("utf8"),
        ])
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).expect("the csv");
    let _ = std::fs::remove_dir_all(&dir);
    let rows = lengths(&text);
    assert_eq!(rows.len(), 17_193, "one row a tick, 0 to 17 192");
    let (lo, hi) = USABLE_M;
    let low = rows.iter().flatten().fold(f64::INFINITY, |m, l| m.min(*l));
    let high = rows.iter().flatten().fold(0.0f64, |m, l| m.max(*l));
    assert!(
        low >= lo - 1e-12 && high <= hi + 1e-12,
        "lengths {low}..{high} m, usable stroke [{lo}, {hi}] m"
    );
    // It did descend from a pose near the lower end: the case still
    // exercises the cushion's edge.
    assert!(low < lo + 0.01, "the lowest length {low} m");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("parked at the end"), "{out}");
}

/// How a paced run with an output is stalled near its planned end.
#[derive(Clone, Copy)]
struct Stall {
    name: &'static str,
    extra: &'static [&'static str],
    /// SIGTERM this long after the driver says it publishes, s.
    term_at_s: Option<f64>,
    /// SIGSTOP this long after it says so, s…
    stop_at_s: f64,
    /// …for this long, s.
    stop_for_s: f64,
}

/// Runs `launchsim run` for 5 s with an engage at 0 s and a motion4sim
/// output to a UDP sink (so it parks at its planned end), stalled as `s`
/// says; returns its stdout and its recording directory.
fn stalled_run(s: Stall) -> (String, PathBuf) {
    use std::io::{BufRead, BufReader};
    use std::time::{Duration, Instant};
    let dir = common::temp_dir(&format!("stall-{}", s.name));
    let rec = dir.join("rec");
    std::fs::create_dir_all(&rec).expect("rec dir");
    let sink = common::UdpSink::start();
    let port = sink.port;
    let mut c = common::launchsim();
    c.args(["run", "--no-ros", "--no-foxglove", "--duration", "5s"])
        .args(["--engage-at", "0s", "--record-dir"])
        .arg(&rec)
        .arg("--output")
        .arg(format!("motion4sim-position:udp:127.0.0.1:{port}"))
        .args(s.extra)
        .env(
            "LAUNCHSIM_IOX_PREFIX",
            common::iox_prefix(&format!("stall{}", s.name)),
        );
    let mut g = common::spawn(c);
    let child = g.0.as_mut().expect("child");
    let pid = child.id() as libc::pid_t;
    let mut out = BufReader::new(child.stdout.take().expect("stdout"));
    let mut text = String::new();
    while !text.contains("publishing on iceoryx2") {
        let mut line = String::new();
        assert!(
            out.read_line(&mut line).expect("reads") > 0,
            "the driver ended before publishing: {text}"
        );
        text.push_str(&line);
    }
    let t0 = Instant::now();
    let at = |secs: f64| {
        let t = Duration::from_secs_f64(secs);
        if let Some(w) = t.checked_sub(t0.elapsed()) {
            std::thread::sleep(w);
        }
    };
    if let Some(t) = s.term_at_s {
        at(t);
        // SAFETY: a signal to our own child.
        unsafe { libc::kill(pid, libc::SIGTERM) };
    }
    at(s.stop_at_s);
    // SAFETY: signals to our own child.
    unsafe { libc::kill(pid, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_secs_f64(s.stop_for_s));
    unsafe { libc::kill(pid, libc::SIGCONT) };
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut out, &mut rest).expect("reads");
    text.push_str(&rest);
    let (_, _, err) = common::output(g.take());
    drop(sink);
    assert!(text.contains("platform:"), "{text}{err}");
    (text, rec)
}

#[test]
fn a_stall_across_the_planned_end_still_ends_through_park_and_every_part_resimulates() {
    // ../shared/repro/end-stall-skips-park: a 0.3 s stall 0.1 s before the
    // end dropped the ticks up to it, and the run stopped with the platform
    // "active at the end", a real controller left up. The end park's
    // bound (bundled platform) is 3.6 s: the last case stalls longer inside
    // it.
    let stalls = [
        Stall {
            name: "catchup",
            extra: &["--no-rt"],
            term_at_s: None,
            stop_at_s: 4.7,
            stop_for_s: 0.8,
        },
        Stall {
            name: "skip",
            extra: &["--no-rt", "--overrun", "skip"],
            term_at_s: None,
            stop_at_s: 4.7,
            stop_for_s: 0.8,
        },
        Stall {
            // Real-time measures as granted (a warning names what is not).
            name: "rt",
            extra: &[],
            term_at_s: None,
            stop_at_s: 4.7,
            stop_for_s: 0.8,
        },
        Stall {
            name: "term",
            extra: &["--no-rt"],
            term_at_s: Some(4.6),
            stop_at_s: 4.6,
            stop_for_s: 0.8,
        },
        Stall {
            name: "inpark",
            extra: &["--no-rt"],
            term_at_s: None,
            stop_at_s: 5.6,
            stop_for_s: 4.5,
        },
    ];
    let runs: Vec<_> = stalls
        .iter()
        .map(|s| {
            let s = *s;
            std::thread::spawn(move || (s.name, stalled_run(s)))
        })
        .collect();
    for r in runs {
        let (name, (out, rec)) = r.join().expect("the run's thread");
        assert!(
            out.contains("parked at the end"),
            "{name}: not parked at the end: {out}"
        );
        assert!(
            out.contains("dropped"),
            "{name}: the stall dropped ticks: {out}"
        );
        let mut parts: Vec<PathBuf> = std::fs::read_dir(&rec)
            .expect("rec dir")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
            .collect();
        parts.sort();
        assert!(!parts.is_empty(), "{name}: no recording");
        for p in &parts {
            common::resim_ok(p);
        }
    }
}

#[test]
fn every_part_of_a_split_recording_resimulates_with_a_command_at_the_seam() {
    // ../shared/repro/split-part-resim: an engage 1 ms before a 1 s split
    // had its event written into the next part, so the part holding its
    // frames failed resim ("tick 999 differs"), in 4 of 5 runs.
    for (k, at) in ["999ms", "1999ms", "1000ms"].iter().enumerate() {
        let dir = common::temp_dir(&format!("seam{k}"));
        let o = common::launchsim()
            .args(["run", "--no-ros", "--no-foxglove", "--no-rt"])
            .args(["--duration", "3s", "--split-every", "1s", "--engage-at", at])
            .arg("--record-dir")
            .arg(&dir)
            .env(
                "LAUNCHSIM_IOX_PREFIX",
                common::iox_prefix(&format!("seam{k}")),
            )
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut parts: Vec<PathBuf> = std::fs::read_dir(&dir)
            .expect("dir")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
            .collect();
        parts.sort();
        assert_eq!(parts.len(), 3, "three parts: {parts:?}");
        for p in &parts {
            common::resim_ok(p);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

const WW4: &str = include_str!("../motion-profiles/profiles/ww4.toml");

#[test]
fn ww4_gains_that_cycle_once_the_servos_saturate_are_refused_naming_the_gain_and_the_cycle() {
    // Issue 29: k_s2 = −3 (and −5) passed the eigenvalue check and left the
    // platform swinging ±51 mm at 10 s; the servo's 0.5 m/s rate limit.
    let launch_and_switch = |spec: &str| {
        common::run_cli(&[
            "sim",
            "--profile",
            "ww4",
            "--duration",
            "10s",
            "--fire-at",
            "0.05s",
            "--isolation-at",
            spec,
        ])
    };
    for (spec, gain) in [
        ("active:-1,-3@0.09s", "k_s2 -3/-3"),
        ("active:-1,-5@0.2s", "k_s2 -5/-5"),
    ] {
        let (ok, out, err) = launch_and_switch(spec);
        assert!(!ok, "accepted: {out}");
        assert!(
            err.contains(&format!("--isolation-at {spec}: {gain} cycles: from "))
                && err.contains("servo rate-limited"),
            "{err}"
        );
    }
    // The bundled gain settles after the same launch.
    let (ok, out, err) = launch_and_switch("active:-1,-0.5@0.09s");
    assert!(ok, "{err}");
    assert!(!out.contains("END STOP"), "{out}");
    // Gains given with `passive` are checked for the later switch, and the
    // refusal says so.
    let (ok, _, err) = common::run_cli(&[
        "sim",
        "--profile",
        "ww4",
        "--duration",
        "2s",
        "--isolation-at",
        "passive:0,5@1s",
    ]);
    assert!(!ok);
    assert!(
        err.contains("unstable") && err.contains("refused with passive too: active would use them"),
        "{err}"
    );
}

#[test]
fn a_ww4_mount_that_reaches_its_travel_strikes_its_stop_an_event_recorded_and_resimulated() {
    let p = common::edited_profile(
        &WW4.replacen("servo_stroke_m = 0.03 ", "servo_stroke_m = 0.0005 ", 1),
        "stops",
        "stops.toml",
        "travel_m = 0.04 ",
        "travel_m = 0.001 ",
    );
    let dir = common::temp_dir("stops_rec");
    let o = common::launchsim()
        .args([
            "run",
            "--no-ros",
            "--no-iceoryx",
            "--no-rt",
            "--no-foxglove",
        ])
        .args([
            "--max-late",
            "10000",
            "--duration",
            "1s",
            "--fire-at",
            "0.05s",
        ])
        .arg("--profile")
        .arg(&p)
        .arg("--record-dir")
        .arg(&dir)
        .output()
        .expect("runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains("END STOP struck: the rear mount's travel at")
            && out.contains("END STOP struck: the front mount's travel at"),
        "{out}"
    );
    let file = common::one_file(&dir);
    let rec = recordings::reader::read_file(&file).expect("reads");
    let strikes: Vec<_> = rec
        .events
        .iter()
        .filter(|e| e.kind as u32 == bridges::wire::event_kind::STOP_STRUCK)
        .collect();
    assert!(strikes.len() >= 2, "{:?}", rec.events);
    assert!(strikes.iter().all(|e| {
        [
            bridges::wire::stop::MOUNT_FRONT,
            bridges::wire::stop::MOUNT_REAR,
        ]
        .contains(&e.reason)
            && e.text.starts_with("end stop struck at ")
            && e.text.contains(" m/s")
    }));
    common::resim_ok(&file);
}

/// Runs `launchsim ARGS` and kills it after `limit`: `None` if it had to.
fn bounded(args: &[&str], limit: std::time::Duration) -> Option<std::process::Output> {
    let mut child = common::launchsim()
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawns");
    let t0 = std::time::Instant::now();
    while t0.elapsed() < limit {
        if child.try_wait().expect("waits").is_some() {
            return Some(child.wait_with_output().expect("output"));
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

#[test]
fn a_nan_mount_position_is_refused_by_name_and_no_verb_spins_on_it() {
    // Issue 29: NaN in the WW-4's `mounts.on_carrier_m` made `modes` and
    // `sim` spin at 90 % CPU for over 10 minutes (nalgebra's unbounded
    // Schur decomposition); NaN in `platform.pivot_m` was reported as an
    // unstable gain; 100 m of rocket travel and a mount 100 m or 1e300 m
    // from its carrier's centre were accepted.
    for (name, from, to, key) in [
        (
            "nan_mount.toml",
            "on_carrier_m = [-1.0, -2.0]",
            "on_carrier_m = [nan, -2.0]",
            "`mounts.on_carrier_m[0]` = NaN m",
        ),
        (
            "far_mount.toml",
            "on_carrier_m = [-1.0, -2.0]",
            "on_carrier_m = [-100.0, -2.0]",
            "`mounts.on_carrier_m[0]` = -100 m",
        ),
        (
            "huge_mount.toml",
            "on_carrier_m = [-1.0, -2.0]",
            "on_carrier_m = [1e300, -2.0]",
            "`mounts.on_carrier_m[0]` = 1e300 m",
        ),
        (
            "nan_pivot.toml",
            "pivot_m = [0.0, 0.4]",
            "pivot_m = [nan, 0.4]",
            "`platform.pivot_m[0]` = NaN m",
        ),
        (
            "travel.toml",
            "travel_m = 1.5 ",
            "travel_m = 100.0 ",
            "`rocket.travel_m` = 100 m",
        ),
    ] {
        let p = common::edited_profile(WW4, "nanmount", name, from, to);
        let p = p.to_str().expect("utf8");
        for verb in [
            &["modes", "--profile", p][..],
            &["sim", "--profile", p, "--duration", "1s"][..],
        ] {
            let o = bounded(verb, std::time::Duration::from_secs(30))
                .unwrap_or_else(|| panic!("{verb:?} did not end within 30 s"));
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(1), "{verb:?}: {err}");
            assert!(err.contains(name) && err.contains(key), "{verb:?}: {err}");
        }
    }
}

#[test]
fn a_rate_the_platform_cannot_keep_its_bounds_at_is_named_as_the_cause() {
    // Issue 29: `sim --profile ags17 --rate-hz 100` failed on the
    // platform's park time with no word that the rate was the cause.
    let (ok, _, err) = common::run_cli(&["sim", "--profile", "ags17", "--rate-hz", "100"]);
    assert!(!ok);
    assert!(
        err.contains("`safety.park_time_s`")
            && err.contains("at this tick: --rate-hz 100 (ticks of 0.01s)")
            && err.contains("at the profile's own tick (0.001s) it loads"),
        "{err}"
    );
}

#[test]
fn the_command_line_refuses_what_would_mislead_with_the_real_reason() {
    // Issue 29: negative values met clap's "unexpected argument '-5'", a
    // bare `5` was taken as seconds, a fire inside the last tick was
    // accepted and then rejected, and `--platform none` was a missing file.
    for (args, want) in [
        (
            &["sim", "--duration", "-5s"][..],
            "negative durations are not allowed",
        ),
        (
            &["sim", "--fire-at", "-1s"][..],
            "negative durations are not allowed",
        ),
        (
            &["sim", "--duration", "5"][..],
            "`5` is not a duration: no unit",
        ),
        (
            &["sim", "--duration", "5s", "--fire-at", "4.9995s"][..],
            "after the run's last tick (4999 at 4.999s; --duration 5s)",
        ),
        (
            &["sim", "--platform", "none"][..],
            "`none`: no bundled platform of that name and no such file (bundled: hexapod-6dof",
        ),
        (
            &["sim", "--profile", "mfuu"][..],
            "`mfuu`: no bundled profile of that name and no such file (bundled: mfu, bm21, ags17, ww4)",
        ),
        (
            &["sim", "--rate-hz", "-5"][..],
            "-5 Hz: the rate must be positive",
        ),
    ] {
        let (ok, _, err) = common::run_cli(args);
        assert!(!ok, "{args:?} accepted");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    // `fire --elevation -5` reaches the driver's own check (no driver
    // here: the client says so, not clap).
    let (ok, _, err) = common::run_cli(&["fire", "--elevation", "-5", "--timeout", "200ms"]);
    assert!(!ok);
    assert!(!err.contains("unexpected argument"), "{err}");
}
