//! The command line as a user meets it: bad profiles and arguments exit
//! non-zero with one message naming the file, the key and what was wrong;
//! the verbs run and print what they promise.

use std::path::PathBuf;
use std::process::{Command, Output};

fn launchsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_launchsim"))
        .args(args)
        .output()
        .expect("launchsim runs")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

const MFU: &str = include_str!("../motion-profiles/profiles/mfu.toml");

fn temp_profile(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("launchsim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write profile");
    p
}

/// Runs `sim` on an edited profile and returns stderr, asserting failure.
fn sim_fails_with(name: &str, edited: &str) -> String {
    assert_ne!(edited, MFU, "the edit did not apply");
    fails_with("--profile", name, edited)
}

/// Runs `sim FLAG FILE` with `edited` in FILE; one line naming FILE, exit 1.
fn fails_with(flag: &str, name: &str, edited: &str) -> String {
    let p = temp_profile(name, edited);
    let o = launchsim(&["sim", flag, p.to_str().expect("utf8"), "--duration", "10ms"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert!(err.contains(name), "names the file: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one message: {err}");
    err
}

#[test]
fn an_unknown_key_is_named() {
    let err = sim_fails_with(
        "unknown.toml",
        &MFU.replace("[geometry]\n", "[geometry]\nwheelbase_m = 5.0\n"),
    );
    assert!(
        err.contains("unknown field `wheelbase_m`") && err.contains("[geometry]"),
        "{err}"
    );
}

#[test]
fn a_missing_key_is_named() {
    let err = sim_fails_with("missing.toml", &MFU.replace("body_mass_kg = 3800.0", ""));
    assert!(
        err.contains("in [vehicle]: missing field `body_mass_kg`"),
        "{err}"
    );
}

#[test]
fn a_negative_mass_is_named_with_its_value() {
    let err = sim_fails_with(
        "negative.toml",
        &MFU.replace("body_mass_kg = 3800.0", "body_mass_kg = -3800.0"),
    );
    assert!(
        err.contains("vehicle.body_mass_kg")
            && err.contains("-3800")
            && err.contains("must lie in [10, 1000000] kg"),
        "{err}"
    );
}

#[test]
fn absurd_model_values_are_refused_by_range_naming_the_key() {
    // Were accepted, then failed the discretisation ("the transition matrix
    // is not finite") or published 1e292 m/s² for a tick.
    let err = sim_fails_with(
        "huge.toml",
        &MFU.replace(
            "front_tyre_stiffness_n_per_m = 647000.0",
            "front_tyre_stiffness_n_per_m = 1e300",
        ),
    );
    assert!(
        err.contains("`vehicle.front_tyre_stiffness_n_per_m` = 1e300")
            && err.contains("must lie in"),
        "{err}"
    );
    let err = sim_fails_with(
        "tiny.toml",
        &MFU.replace("body_mass_kg = 3800.0", "body_mass_kg = 1e-30"),
    );
    assert!(err.contains("`vehicle.body_mass_kg` = 1e-30"), "{err}");
    let err = bm21_fails_with(
        "relax.toml",
        "relaxation_length_long_m = ",
        "relaxation_length_long_m = 1e-9 #",
    );
    assert!(
        err.contains("`tyres.relaxation_length_long_m` = 1e-9") && err.contains("[0.05, 5]"),
        "{err}"
    );
}

#[test]
fn a_non_finite_value_is_named() {
    let err = sim_fails_with(
        "nan.toml",
        &MFU.replace(
            "a5_launcher_stand_to_joint_m = 0.6",
            "a5_launcher_stand_to_joint_m = nan",
        ),
    );
    assert!(
        err.contains("geometry.a5_launcher_stand_to_joint_m") && err.contains("finite"),
        "{err}"
    );
}

#[test]
fn a_zero_tick_is_named() {
    let err = sim_fails_with("dt0.toml", &MFU.replace("dt_ns = 1_000_000", "dt_ns = 0"));
    assert!(err.contains("sim.dt_ns") && err.contains("= 0"), "{err}");
}

#[test]
fn a_fire_time_beyond_the_duration_is_refused() {
    let o = launchsim(&["sim", "--duration", "2s", "--fire-at", "2.5s"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("--fire-at 2.5s") && err.contains("beyond"),
        "{err}"
    );
}

#[test]
fn a_missing_profile_file_is_named() {
    let o = launchsim(&["sim", "--profile", "/nonexistent/x.toml"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("/nonexistent/x.toml"), "{err}");
}

#[test]
fn sim_writes_every_frame_to_csv_and_reports_the_drop() {
    let dir = std::env::temp_dir().join(format!("launchsim-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let csv = dir.join("frames.csv");
    let o = launchsim(&[
        "sim",
        "--duration",
        "2s",
        "--fire-at",
        "0.5s",
        "--csv",
        csv.to_str().expect("utf8"),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("500ms fire (tick 500)") || out.contains("0.5s fire (tick 500)"),
        "{out}"
    );
    assert!(
        out.contains("launcher pitch") && out.contains("-0.065"),
        "{out}"
    );
    let body = std::fs::read_to_string(&csv).expect("csv");
    assert_eq!(body.lines().count(), 2001);
}

#[test]
fn run_paces_a_launch_and_prints_loop_statistics() {
    let o = launchsim(&[
        "run",
        "--duration",
        "300ms",
        "--fire-at",
        "100ms",
        "--no-rt",
        "--no-ros",
        "--no-iceoryx",
        "--no-record",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("wake-up latency") && out.contains("p99.9="),
        "{out}"
    );
    assert!(out.contains("0.1s fire (tick 100)"), "{out}");
}

#[test]
fn modes_lists_the_mfu_modes_with_dominant_coordinates() {
    let o = launchsim(&["modes", "--profile", "mfu", "--attack-angle-deg", "45"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("attack angle 45°"), "{out}");
    for c in ["q1 front unsprung", "phi2 launcher angle", "oscillatory"] {
        assert!(out.contains(c), "{c} missing: {out}");
    }
}

#[test]
fn profiles_lists_the_default() {
    let (out, _) = text(&launchsim(&["profiles"]));
    assert!(out.starts_with("mfu (default)"), "{out}");
}

#[test]
fn every_verb_has_help() {
    for verb in [
        "run",
        "sim",
        "modes",
        "profiles",
        "bench",
        "fire",
        "abort",
        "reset",
        "echo",
        "events",
        "resim",
        "recover",
        "inspect",
        "replay",
        "pause",
        "resume",
        "step",
        "set-isolation",
    ] {
        let o = launchsim(&[verb, "--help"]);
        assert!(o.status.success(), "{verb}");
        assert!(text(&o).0.contains("Usage:"), "{verb}");
    }
    assert!(launchsim(&["bench", "loop", "--help"]).status.success());
}

#[test]
fn bench_tick_times_identical_offline_runs_and_refuses_a_single_one() {
    let o = launchsim(&[
        "bench",
        "tick",
        "--profile",
        "ags17",
        "--burst",
        "2",
        "--fire-every",
        "100ms",
        "--duration",
        "300ms",
        "--reps",
        "3",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("least of 3 runs  n=300 "), "{out}");
    assert!(out.contains("every run        n=900 "), "{out}");
    assert!(
        out.lines()
            .any(|l| l.starts_with("RESULT tick_least_us p50=") && l.ends_with("reps=3 ticks=300")),
        "{out}"
    );
    let o = launchsim(&["bench", "tick", "--reps", "1"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).1.contains("--reps 1: at least 2 runs"),
        "{}",
        text(&o).1
    );
}

#[test]
fn bench_loop_pools_its_runs_and_refuses_a_spin_past_four_fifths_of_a_tick() {
    let o = launchsim(&[
        "bench",
        "loop",
        "--profile",
        "mfu",
        "--duration",
        "200ms",
        "--fire-every",
        "100ms",
        "--reps",
        "2",
        "--no-rt",
        "--spin-us",
        "800",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("run 1/2: wake-up p50="), "{out}");
    assert!(out.contains("run 2/2: wake-up p50="), "{out}");
    assert!(out.contains("tick compute     n=400 "), "{out}");
    assert!(
        out.lines()
            .any(|l| l.starts_with("RESULT tick_compute_us p50=") && l.ends_with("ticks=400")),
        "{out}"
    );
    let o = launchsim(&["bench", "loop", "--reps", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("--reps 0"), "{}", text(&o).1);
    let o = launchsim(&["bench", "loop", "--spin-us", "801", "--no-rt"]);
    assert_ne!(o.status.code(), Some(0));
    assert!(
        text(&o)
            .1
            .contains("--spin-us 801: at most four fifths of a tick (800 µs"),
        "{}",
        text(&o).1
    );
}

#[test]
fn a_ros_distro_mismatch_is_refused_before_any_dds_starts() {
    let o = Command::new(env!("CARGO_BIN_EXE_launchsim"))
        .args([
            "run",
            "--duration",
            "100ms",
            "--no-rt",
            "--no-iceoryx",
            "--no-record",
        ])
        .env("ROS_DISTRO", "rolling")
        .output()
        .expect("runs");
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ROS_DISTRO=rolling") && err.contains("--no-ros"),
        "{err}"
    );
}

#[test]
fn a_bad_ros_domain_is_named() {
    let o = Command::new(env!("CARGO_BIN_EXE_launchsim"))
        .args([
            "run",
            "--duration",
            "100ms",
            "--no-rt",
            "--no-iceoryx",
            "--no-record",
        ])
        .env("ROS_DOMAIN_ID", "999")
        .output()
        .expect("runs");
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("ROS_DOMAIN_ID=999"), "{err}");
}

const PLATFORM: &str = include_str!("../motion-profiles/platforms/hexapod-6dof.toml");

/// Runs `sim` with an edited platform profile; returns stderr, asserting failure.
fn platform_fails_with(name: &str, edited: &str) -> String {
    assert_ne!(edited, PLATFORM, "the edit did not apply");
    fails_with("--platform", name, edited)
}

#[test]
fn a_bad_platform_profile_is_refused_with_file_key_and_reason() {
    let err = platform_fails_with(
        "unreachable.toml",
        &PLATFORM.replace("neutral_height_m = 0.6607", "neutral_height_m = 0.3"),
    );
    assert!(
        err.contains("`geometry.neutral_height_m`") && err.contains("unreachable"),
        "{err}"
    );
    let err = platform_fails_with(
        "limits.toml",
        &PLATFORM.replace("velocity_deg_s = 30.0", "velocity_deg_s = -30.0"),
    );
    assert!(
        err.contains("`limits.roll.velocity_deg_s` = -30 °/s")
            && err.contains("must lie in (0, 1000] °/s"),
        "{err}"
    );
    let err = platform_fails_with(
        "typo.toml",
        &PLATFORM.replace("[gate]\n", "[gate]\nbandwith = 3\n"),
    );
    assert!(err.contains("unknown field `bandwith`"), "{err}");
    let o = launchsim(&["sim", "--platform", "nosuch", "--duration", "10ms"]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn platform_refusals_name_the_key_as_the_file_writes_it_in_its_units() {
    // Each was named by another key, in radians, or blamed on another key.
    for (from, to, want) in [
        (
            "input_limit_deg_s2 = 5000.0",
            "input_limit_deg_s2 = 1e300",
            &["`cueing.input_limit_deg_s2`", "°/s²"][..],
        ),
        (
            "[tilt]\nscale = 0.3",
            "[tilt]\nscale = nan",
            &[
                "`tilt.scale` = NaN",
                "must be a finite number in [-100, 100]",
            ],
        ),
        (
            "max_deg = 15.0",
            "max_deg = 21.0000001",
            &["`tilt.max_deg`", "(0, 21]°, got 21.0000001°"],
        ),
        (
            "park_time_s = 5.0",
            "park_time_s = 3.0",
            &["`safety.park_time_s`", "3 s is shorter than the"],
        ),
        (
            "max_m = 0.259",
            "max_m = 1e300",
            &["`limits.surge.max_m` = 1e300 m", "must lie in [0.001, 5] m"],
        ),
        (
            "base_radius_m = 0.747",
            "base_radius_m = 1e300",
            &["`geometry.base_radius_m`"],
        ),
        (
            "name = \"hexapod-6dof\"",
            "name = \" \"",
            &["`name`", "text of 1 to 64 bytes"],
        ),
    ] {
        let err = platform_fails_with("keys.toml", &PLATFORM.replacen(from, to, 1));
        for w in want {
            assert!(err.contains(w), "{to}: {w} in {err}");
        }
    }
}

#[test]
fn the_estop_that_stopped_against_both_stroke_ends_now_parks() {
    // ../shared/repro/estop-stuck-at-stroke-ends: the e-stop at 23.5 s was
    // still in e-stop at 150 s, actuator 1 at the lower and 4 at the upper
    // end of the usable stroke.
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/estop-stuck-at-stroke-ends");
    let arg = |f: &str| dir.join(f).to_str().expect("utf8").to_string();
    let (profile, platform) = (arg("profile.toml"), arg("platform.toml"));
    let o = launchsim(&[
        "sim",
        "--profile",
        &profile,
        "--platform",
        &platform,
        "--duration",
        "40s",
        "--no-flights",
        "--engage-at",
        "0us",
        "--program-at",
        "salvo@2709962us",
        "--engage-at",
        "6067419us",
        "--estop-at",
        "7788989us",
        "--engage-at",
        "10471960us",
        "--park-at",
        "11674513us",
        "--engage-at",
        "17099504us",
        "--program-at",
        "five@22086135us",
        "--estop-at",
        "23499917us",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("parked at the end"), "{out}");
    let parks: Vec<f64> = out
        .lines()
        .filter(|l| l.contains("platform parked: e-stop took"))
        .map(|l| {
            l.split("took ")
                .nth(1)
                .and_then(|r| r.split('s').next())
                .and_then(|r| r.parse().ok())
                .expect("a time")
        })
        .collect();
    assert!(!parks.is_empty(), "{out}");
    assert!(
        parks.iter().all(|t| *t <= 5.0),
        "within park_time_s = 5 s: {parks:?}"
    );
}

#[test]
fn a_closed_stdout_ends_sim_quietly() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_launchsim"))
        .args(["sim", "--duration", "30s", "--csv", "/dev/stdout"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawns");
    let mut first = [0u8; 64];
    child
        .stdout
        .take()
        .expect("stdout")
        .read_exact(&mut first)
        .expect("output");
    // The pipe is closed here (dropped), as `| head` does.
    let o = child.wait_with_output().expect("ends");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    use std::os::unix::process::ExitStatusExt;
    assert!(
        o.status.success() || o.status.signal() == Some(libc::SIGPIPE),
        "{:?}: {err}",
        o.status
    );
}

#[test]
fn platforms_lists_the_bundled_platform() {
    let o = launchsim(&["platforms"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("hexapod-6dof (default)"), "{out}");
}

#[test]
fn the_cueing_report_writes_its_summary_and_plot() {
    let dir = std::env::temp_dir().join(format!("launchsim-report-{}", std::process::id()));
    let o = launchsim(&["cueing-report", "--out", dir.to_str().expect("utf8")]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    for want in [
        "surge",
        "sway",
        "heave",
        "roll",
        "pitch",
        "yaw",
        "actuators:",
        "min margin",
        "heave kick",
    ] {
        assert!(out.contains(want), "{want}: {out}");
    }
    // The kick's first peak reaches the platform at the heave scale (0.2).
    let line = out
        .lines()
        .find(|l| l.starts_with("heave kick"))
        .expect("line");
    let ratio: f64 = line
        .split("ratio ")
        .nth(1)
        .and_then(|r| r.split(',').next())
        .and_then(|r| r.parse().ok())
        .expect("ratio");
    assert!((ratio - 0.2).abs() < 0.01, "{line}");
    let txt = std::fs::read_to_string(dir.join("cueing-report.txt")).expect("txt");
    assert!(out.starts_with(&txt), "the file holds the summary");
    let png = std::fs::read(dir.join("cueing-report.png")).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(png.len() > 10_000, "a real plot: {} bytes", png.len());
    let o = launchsim(&[
        "cueing-report",
        "--fire-at",
        "0.5s",
        "--out",
        dir.to_str().expect("utf8"),
    ]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("not active at the launch"), "{err}");
}

const BM21: &str = include_str!("../motion-profiles/profiles/bm21.toml");

/// Runs `sim` on an edited BM-21 profile; returns stderr, asserting failure.
fn bm21_fails_with(name: &str, from: &str, to: &str) -> String {
    assert!(BM21.contains(from), "fixture {from:?}");
    fails_with("--profile", name, &BM21.replacen(from, to, 1))
}

#[test]
fn bad_bm21_salvos_and_layings_are_refused_at_load() {
    let e = bm21_fails_with(
        "tube41.toml",
        "tubes = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20,",
        "tubes = [1, 2, 41,",
    );
    assert!(e.contains("salvo.tubes[2]") && e.contains("1 to 40"), "{e}");
    let e = bm21_fails_with(
        "twice.toml",
        "tubes = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20,",
        "tubes = [1, 2, 1,",
    );
    assert!(e.contains("salvo.tubes[2]") && e.contains("already"), "{e}");
    let e = bm21_fails_with("ts0.toml", "delay_s = 0.5", "delay_s = 0.0");
    assert!(e.contains("salvo.delay_s") && e.contains("(0, 10]"), "{e}");
    let e = bm21_fails_with("elev.toml", "elevation_deg = 25.0", "elevation_deg = 60.0");
    assert!(
        e.contains("launcher.elevation_deg") && e.contains("[0, 55]"),
        "{e}"
    );
    let e = bm21_fails_with("trav.toml", "traverse_deg = 30.0", "traverse_deg = 80.0");
    assert!(
        e.contains("launcher.traverse_deg") && e.contains("[-102, 70]"),
        "{e}"
    );
    // A program's own laying is held to the same limits.
    let e = bm21_fails_with("pelev.toml", "elevation_deg = 45.0", "elevation_deg = 70.0");
    assert!(
        e.contains("program[1].elevation_deg") && e.contains("[0, 55]"),
        "{e}"
    );
    let e = bm21_fails_with("ptrav.toml", "traverse_deg = 0.0", "traverse_deg = -120.0");
    assert!(
        e.contains("program[1].traverse_deg") && e.contains("[-102, 70]"),
        "{e}"
    );
    // Rockets the vehicle cannot carry: its heave mass would go negative.
    let e = bm21_fails_with("heavy.toml", "mass_kg = 66.6", "mass_kg = 578.0");
    assert!(
        e.contains("rocket.mass_kg") && e.contains("not positive definite"),
        "{e}"
    );
    // A user program's errors name it by its own index.
    let e = bm21_fails_with(
        "pshots.toml",
        "name = \"five\"\nshots = 5",
        "name = \"five\"\nshots = 0",
    );
    assert!(e.contains("program[0].shots"), "{e}");
    // The MFU has one laying: a program cannot lay it.
    let e = sim_fails_with(
        "mfulaid.toml",
        &MFU.replacen(
            "at = [\"0s\", \"1.5s\"]",
            "at = [\"0s\", \"1.5s\"]\nelevation_deg = 40.0",
            1,
        ),
    );
    assert!(
        e.contains("program[0].elevation_deg") && e.contains("one laying"),
        "{e}"
    );
}

#[test]
fn a_program_fires_at_its_own_laying_and_unknown_programs_are_named() {
    // `five` at the profile's laying (25°, 30° right), then `five-far` at
    // its own (45°, straight ahead): the launcher is re-laid between them.
    let o = launchsim(&[
        "sim",
        "--profile",
        "bm21",
        "--duration",
        "5s",
        "--program-at",
        "five@0.2s",
        "--program-at",
        "five-far@2.7s",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("launches 10"), "{out}");
    let rows: Vec<Vec<f64>> = out
        .lines()
        .skip_while(|l| !l.starts_with("rounds ("))
        .skip(2)
        .take(10)
        .map(|l| {
            l.split_whitespace()
                .map(|x| x.parse().expect("number"))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 10, "{out}");
    for (k, r) in rows.iter().enumerate() {
        let (elev, trav, range) = (r[3], r[4], r[5]);
        if k < 5 {
            assert!(
                (elev - 25.0).abs() < 0.3 && (trav - 30.0).abs() < 0.3,
                "{r:?}"
            );
            assert!((range - 15_400.0).abs() < 400.0, "{r:?}");
        } else {
            // Near the 9M22U's longest range (19.1 km at 45-50° here).
            assert!((elev - 45.0).abs() < 0.3 && trav.abs() < 0.3, "{r:?}");
            assert!(range > 18_500.0, "{r:?}");
        }
    }
    // Re-laying while a launch is under way is refused, and said.
    let o = launchsim(&[
        "sim",
        "--profile",
        "bm21",
        "--duration",
        "2.5s",
        "--fire-at",
        "0.1s",
        "--program-at",
        "five-far@0.2s",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("rejected fire") && out.contains("re-laid while a launch is under way"),
        "{out}"
    );
    // A program laid as the profile is needs no re-laying.
    let same = temp_profile(
        "same.toml",
        &format!(
            "{BM21}\n[[program]]\nname = \"same\"\nshots = 2\ninterval = \"200ms\"\nelevation_deg = 25.0\ntraverse_deg = 30.0\n"
        ),
    );
    let o = launchsim(&[
        "sim",
        "--profile",
        same.to_str().expect("utf8"),
        "--duration",
        "1s",
        "--fire-at",
        "0s",
        "--program-at",
        "same@0.1s",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("launches 3") && !out.contains("rejected fire"),
        "{out}"
    );
    let o = launchsim(&["sim", "--profile", "bm21", "--program-at", "nine@0s"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("no program 'nine'") && err.contains("salvo, five, five-far"),
        "{err}"
    );
}

#[test]
fn the_bm21_runs_a_salvo_offline_and_has_modes() {
    let o = launchsim(&[
        "sim",
        "--profile",
        "bm21",
        "--duration",
        "3s",
        "--fire-at",
        "0.5s",
        "--fire-at",
        "1s",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("launches 2") && out.contains("fault frames 0"),
        "{out}"
    );
    let o = launchsim(&["modes", "--profile", "bm21"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("θ body pitch") && out.contains("y sway [m]"),
        "{out}"
    );
}

#[test]
fn the_sweep_runs_cases_in_parallel_and_names_the_best_delay() {
    let dir = std::env::temp_dir().join(format!("launchsim-sweep-{}", std::process::id()));
    let o = launchsim(&[
        "sweep",
        "--param",
        "salvo.delay_s=0.46,0.50,0.56",
        "--shots",
        "5",
        "--out",
        dir.to_str().expect("utf8"),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("3/3 cases"), "progress: {err}");
    // The papers' rows beneath ours, and their optimum.
    assert!(
        out.contains("paper | +0.206 -2.201 -2.574 -1.971 -1.426 | -2.043, 0.481 | 15310.5, 5.85 | -95.57, 6.42"),
        "{out}"
    );
    assert!(
        out.contains("Table 2 over the same delays: smallest at 0.5 (0.481"),
        "{out}"
    );
    assert!(
        out.contains("smallest at salvo.delay_s = 0.5 "),
        "the paper's best delay: {out}"
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(
        csv.starts_with("salvo.delay_s,bounce_1_rad,range_1_m,lateral_1_m"),
        "{csv}"
    );
    let png = std::fs::read(dir.join("sweep.png")).expect("png");
    assert_eq!(&png[..4], b"\x89PNG");
    for (param, want) in [
        ("salvo.nope=1,2", "salvo.nope"),
        ("salvo.delay_s=0.6:0.4:0.1", "START ≤ STOP"),
        ("salvo.delay_s=0,0.5", "salvo.delay_s"),
    ] {
        let o = launchsim(&["sweep", "--param", param, "--no-flight"]);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(1), "{param}: {err}");
        assert!(err.contains(want), "{param}: {err}");
    }
}

#[test]
fn the_mfu_sweeps_its_launch_study_over_the_attack_angle() {
    let dir = std::env::temp_dir().join(format!("launchsim-sweep-mfu-{}", std::process::id()));
    let o = launchsim(&[
        "sweep",
        "--profile",
        "mfu",
        "--param",
        "attack_angle_deg=30:60:5",
        "--out",
        dir.to_str().expect("utf8"),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("7/7 cases of one launch from rest"), "{err}");
    // The calibrated drop at 30° (seed 002 §4: 0.065 rad), the paper's row beneath.
    let rows: Vec<&str> = out.lines().collect();
    assert!(rows[0].starts_with("geometry.attack_angle_deg |"), "{out}");
    assert!(
        rows[1].contains("30.0000 |") && rows[1].contains("-0.06500"),
        "{out}"
    );
    assert!(rows[2].trim_start().starts_with("paper |"), "{out}");
    assert!(out.contains("60.0000 |"), "{out}");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 8, "{csv}");
    for f in ["sweep.png", "sweep.svg"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    // The salvo's option is refused with the reason.
    let o = launchsim(&[
        "sweep",
        "--profile",
        "mfu",
        "--param",
        "attack_angle_deg=30",
        "--shots",
        "2",
    ]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("one launch"), "{err}");
}
