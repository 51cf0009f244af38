//! Every paced run is recorded to MCAP: the official Python readers (`mcap`,
//! `mcap-ros2-support`) open the file, decode every message and find the
//! ROS 2 messages equal to the raw frames of the same stamp; the metadata
//! and the attached profile describe the run; and re-simulating the
//! recorded commands offline gives the recorded frames bit for bit.

mod common;

use common::*;
use rt_core::command::{CommandKind, Handoff, StampedCommand};
use rt_core::executive::RunLog;
use std::time::Duration;

fn json_number(text: &str, key: &str) -> Vec<u64> {
    let pat = format!("\"{key}\": ");
    text.match_indices(&pat)
        .filter_map(|(i, _)| {
            text[i + pat.len()..]
                .split(|c: char| !c.is_ascii_digit())
                .next()
                .and_then(|n| n.parse().ok())
        })
        .collect()
}

#[test]
fn a_recorded_run_reads_back_with_the_official_readers_and_resimulates_bit_for_bit() {
    let prefix = iox_prefix("record");
    let dir = temp_dir("record");
    let rec_dir = dir.join("recordings");
    let mut drv = launchsim();
    drv.args([
        "run",
        "--no-ros",
        "--no-rt",
        "--max-late",
        "10000",
        "--duration",
        "3s",
    ])
    .args([
        "--fire-at",
        "0.5s",
        "--engage-at",
        "0s",
        "--record-dir",
        rec_dir.to_str().expect("utf8"),
    ])
    .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut drv = spawn(drv);
    wait_for_driver(&prefix);
    for (args, code) in [
        (&["fire", "--program", "pair"][..], 0),
        (&["estop"][..], 0),
        (&["engage"][..], 1),
        (&["fire", "--at", "0.001s"][..], 1),
    ] {
        let o = launchsim()
            .args(args)
            .env("LAUNCHSIM_IOX_PREFIX", &prefix)
            .output()
            .expect("client");
        assert_eq!(o.status.code(), Some(code), "{args:?}");
    }
    let (ok, out, err) = output(drv.take());
    assert!(ok, "driver: {out}{err}");
    let file = &one_file(&rec_dir);
    assert!(
        file.file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.ends_with("Z-mfu.mcap")),
        "{file:?}"
    );
    assert!(
        out.contains("recording: ") && out.contains("3000 frames"),
        "{out}"
    );

    let summary_path = dir.join("summary.json");
    let frames_path = dir.join("frames.hex");
    let o = python()
        .arg(peer("mcap_check.py"))
        .arg(file)
        .arg(&summary_path)
        .arg(&frames_path)
        .output()
        .expect("python");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read(&summary_path);
    assert!(s.contains("\"profile\": \"ros2\""), "{s}");
    assert!(
        s.contains("\"schema_encodings\": [\n  \"ros2msg\"\n ]"),
        "{s}"
    );
    assert!(s.contains("\"zstd\""), "{s}");
    assert!(s.contains("\"mismatches\": []"), "{s}");
    for topic in [
        "/launchsim/truck/imu",
        "/launchsim/launcher/imu",
        "/launchsim/truck/accel",
        "/launchsim/launcher/accel",
        "/launchsim/truck/twist",
        "/launchsim/launcher/twist",
        "/launchsim/platform/pose_setpoint",
        "/launchsim/platform/twist_setpoint",
        "/launchsim/platform/accel_setpoint",
        "/launchsim/platform/actuator_commands",
        "/launchsim/motion_frame",
    ] {
        assert!(s.contains(&format!("\"{topic}\": 3000")), "{topic}: {s}");
    }
    // The frame channel has its schema, decoded field by field by
    // mcap-ros2-support (equal to the raw frame); every channel offers its QoS.
    assert!(
        s.contains("\"/launchsim/motion_frame\": [\n   \"cdr\",\n   \"launchsim_msgs/msg/MotionFrame\"\n  ]"),
        "{s}"
    );
    assert!(s.contains("\"frames_decoded\": 3000"), "{s}");
    assert!(s.contains("\"channels_without_qos\": []"), "{s}");
    assert!(s.contains("\"ROS_DISTRO\": \"jazzy\""), "{s}");
    assert!(
        out.contains("recording: 1 of 1 files given message indexes"),
        "{out}"
    );
    // A third reader: rosbags' AnyReader (it selects chunks by their message
    // indexes) decodes every message of every channel with the recorded QoS,
    // the frames bit for bit equal to mcap's.
    let rb_path = dir.join("rosbags.json");
    let o = python()
        .arg(peer("rosbags_check.py"))
        .arg(file)
        .arg(&rb_path)
        .arg(&frames_path)
        .output()
        .expect("python");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rb = read(&rb_path);
    assert!(rb.contains("\"errors\": []"), "{rb}");
    assert!(rb.contains("\"frames_checked\": 3000"), "{rb}");
    assert!(rb.contains("\"frame_mismatches\": []"), "{rb}");
    for (topic, ty) in [
        ("/launchsim/truck/imu", "sensor_msgs/msg/Imu"),
        (
            "/launchsim/platform/actuator_commands",
            "std_msgs/msg/Float64MultiArray",
        ),
        ("/launchsim/motion_frame", "launchsim_msgs/msg/MotionFrame"),
    ] {
        assert!(rb.contains(&format!("\"{topic}\": 3000")), "{topic}: {rb}");
        assert!(
            rb.contains(&format!("\"{topic}\": \"{ty}\"")),
            "{topic}: {rb}"
        );
    }
    let counts = |text: &str| -> u64 {
        let c = &text[text.find("\"counts\"").expect("counts")..];
        let c = &c[..c.find('}').expect("end")];
        c.lines()
            .filter_map(|l| {
                l.trim()
                    .trim_end_matches(',')
                    .rsplit(": ")
                    .next()?
                    .parse::<u64>()
                    .ok()
            })
            .sum()
    };
    assert_eq!(counts(&rb), counts(&s), "rosbags and mcap: {rb}\n{s}");
    let qos = |topic: &str| {
        let q = &rb[rb.rfind(&format!("\"{topic}\": [")).expect("qos")..];
        q[..q.find(']').expect("end")].to_string()
    };
    let imu = qos("/launchsim/truck/imu");
    assert!(
        imu.contains("\"KEEP_LAST\"")
            && imu.contains("\"depth\": 1000")
            && imu.contains("\"BEST_EFFORT\""),
        "{imu}"
    );
    let events = qos("/launchsim/events");
    assert!(
        events.contains("\"RELIABLE\"") && events.contains("\"VOLATILE\""),
        "{events}"
    );
    assert!(s.contains("\"geometry_msgs/msg/PoseStamped\""), "{s}");
    assert!(s.contains("\"std_msgs/msg/Float64MultiArray\""), "{s}");
    assert!(
        s.contains("\"platform_frames\": [\n  \"launchsim_platform_base\"\n ]"),
        "{s}"
    );
    assert!(
        s.contains("\"platform.toml\""),
        "the platform is attached: {s}"
    );
    assert!(
        s.contains("engage refused") || s.contains("e-stop in progress"),
        "the refused engage is recorded: {s}"
    );
    assert!(s.contains("\"sensor_msgs/msg/Imu\""), "{s}");
    assert!(s.contains("\"launchsim_msgs/msg/LaunchEvent\""), "{s}");
    assert!(s.contains("\"profile fnv1a64\""), "{s}");
    assert!(
        s.contains("\"frames not taken by the recorder\": \"0\""),
        "{s}"
    );
    assert!(s.contains("\"real-time granted\""), "{s}");
    assert!(
        s.contains(r#"model = \"mfu\""#),
        "the attached profile: {s}"
    );
    // Events: numbered from 1 without a gap; the launches with their ticks.
    let seqs = json_number(&s, "seq");
    assert_eq!(seqs, (1..=seqs.len() as u64).collect::<Vec<_>>(), "{s}");
    assert!(
        s.contains("in the past"),
        "the rejected command is recorded: {s}"
    );

    // Re-simulation: the applied commands of the event log, replayed offline.
    let mut log = RunLog::default();
    for ev in s.split("\"seq\": ").skip(1) {
        let kind = json_number(ev, "kind")[0];
        let tick = json_number(ev, "tick")[0];
        let ck = json_number(ev, "command_kind")[0];
        if kind == bridges::wire::event_kind::APPLIED as u64 {
            let kind = bridges::wire::command_kind_of(ck as u32).expect("a loop command");
            log.commands.push(StampedCommand {
                tick,
                kind,
                id: log.commands.len() as u64,
            });
        }
    }
    assert_eq!(
        log.commands.len(),
        5,
        "engage, 0.5 s, the pair and the e-stop: {s}"
    );
    assert!(log.commands.iter().any(|c| c.kind == CommandKind::EStop));
    let motion_profiles::ModelProfile::Mfu(p) =
        motion_profiles::load("mfu").expect("profile").model
    else {
        panic!("the bundled mfu profile is an MFU")
    };
    let model = motion_profiles::mfu::MfuModel::new(&p, 1_000_000).expect("model");
    let platform = motion_profiles::load_platform(motion_profiles::DEFAULT_PLATFORM, 1_000_000)
        .expect("platform");
    let cueing = rt_core::cueing::Cueing::new(platform.config, 1_000_000).expect("cueing");
    let mut exec = rt_core::Executive::new(model, 2999, None, Handoff::new(64))
        .with_platform(cueing)
        .expect("platform");
    let mut want = Vec::new();
    exec.replay_log(&log, 0, &mut want);
    let got = frames_from_hex(&read(&frames_path));
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(
            g.deterministic_bytes(),
            w.deterministic_bytes(),
            "tick {}",
            w.tick
        );
    }
    assert_eq!(got[2999].shot_index, 3);
}

fn count(mode: &str, file: &std::path::Path) -> (u64, u64) {
    let o = python()
        .arg(peer("mcap_count.py"))
        .arg(mode)
        .arg(file)
        .output()
        .expect("python");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{mode}: {out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: Vec<u64> = out
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    (v[0], v[1])
}

#[test]
fn inspect_plots_a_recordings_launches_and_impacts() {
    let dir = temp_dir("inspect-plot");
    let file = record_quietly(
        &dir.join("rec"),
        &[
            "--profile",
            "bm21",
            "--duration",
            "3s",
            "--program-at",
            "five@0.5s",
        ],
    );
    let plots = dir.join("plots");
    let o = launchsim()
        .arg("inspect")
        .arg(&file)
        .arg("--plot")
        .arg(&plots)
        .output()
        .expect("inspect --plot");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("round impacts:"), "{out}");
    for f in ["launches.png", "launches.svg", "impacts.png", "impacts.svg"] {
        assert!(plots.join(f).is_file(), "{f}: {out}");
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(plots.join("launches.png")).expect("png"),
    ));
    let info = decoder.read_info().expect("header");
    // Six panels in two columns of 560 × 340 px under a 36 px title.
    assert_eq!(
        (info.info().width, info.info().height),
        (1120, 3 * 340 + 36)
    );
    let svg = std::fs::read_to_string(plots.join("launches.svg")).expect("svg");
    assert!(
        svg.contains("launch 1 at 0.500 s") && svg.contains("launcher: pitch rate"),
        "the legend names each launch"
    );
    let svg = std::fs::read_to_string(plots.join("impacts.svg")).expect("svg");
    assert!(svg.contains("aim line") && svg.contains("rounds"));
}

#[test]
fn resim_passes_on_a_recording_and_fails_on_a_tampered_one_at_its_tick() {
    let dir = temp_dir("resim");
    let rec_dir = dir.join("rec");
    let file = record_quietly(
        &rec_dir,
        &["--duration", "2s", "--fire-at", "0.3s", "--fire-at", "1.2s"],
    );
    let out = resim_ok(&file);
    assert!(
        out.contains("2000 recorded frames (ticks 0 to 1999) identical"),
        "{out}"
    );
    assert!(out.contains("2 commands"), "{out}");
    // inspect: topics with counts, the two launches, no drops; --csv of the frames.
    let o = launchsim()
        .arg("inspect")
        .arg(&file)
        .output()
        .expect("inspect");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(
        out.contains("launches: 2") && out.contains("launch 2 at tick 1200"),
        "{out}"
    );
    assert!(out.contains("dropped ticks: none"), "{out}");
    assert!(
        out.lines()
            .any(|l| l.contains("/launchsim/truck/imu") && l.contains(" 2000 messages")),
        "{out}"
    );
    let o = launchsim()
        .args(["inspect", "--csv", "/launchsim/motion_frame"])
        .arg(&file)
        .output()
        .expect("inspect --csv");
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 2001);
    // One bit of the truck's vertical acceleration at tick 1234.
    let tampered = dir.join("tampered.mcap");
    let (n, damage) = recordings::reader::copy(&file, &tampered, |topic, d| {
        // The CDR message: 4 bytes of encapsulation, then the frame.
        if topic.ends_with("/motion_frame") && d[12..20] == 1234u64.to_le_bytes() {
            d[164] ^= 1;
        }
    })
    .expect("copy");
    assert!(n > 14_000 && damage.is_none());
    let o = launchsim()
        .arg("resim")
        .arg(&tampered)
        .output()
        .expect("resim");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("tick 1234") && err.contains("truck.acceleration_m_per_s2[2]"),
        "{err}"
    );
}

#[test]
fn a_killed_recording_keeps_all_but_the_last_100_ms_and_recovers() {
    let prefix = iox_prefix("crash");
    let dir = temp_dir("crash");
    let rec_dir = dir.join("rec");
    let mut drv = launchsim();
    drv.args([
        "run",
        "--no-ros",
        "--no-rt",
        "--max-late",
        "10000",
        "--duration",
        "30s",
    ])
    .args([
        "--fire-at",
        "0.2s",
        "--record-dir",
        rec_dir.to_str().expect("utf8"),
    ])
    .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut drv = spawn(drv);
    wait_for_driver(&prefix);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let mut c = drv.take();
    let killed_at = rt_core::pacing::realtime_ns() as u64;
    c.kill().expect("SIGKILL");
    let _ = c.wait();
    let file = one_file(&rec_dir);
    let (n, last) = count("stream", &file);
    assert!(n > 7 * 1000, "{n} messages");
    assert!(
        last + 100_000_000 >= killed_at,
        "the last message is {} ms before the kill",
        (killed_at - last) / 1_000_000
    );
    // The indexed reader cannot open it; after recover it can, with the same messages.
    let o = python()
        .arg(peer("mcap_count.py"))
        .arg("indexed")
        .arg(&file)
        .output()
        .expect("python");
    assert!(!o.status.success(), "a crashed file has no summary");
    let fixed = dir.join("fixed.mcap");
    let o = launchsim()
        .args(["recover", "-o"])
        .arg(&fixed)
        .arg(&file)
        .output()
        .expect("recover");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(count("indexed", &fixed), (n, last));
    let o = launchsim()
        .arg("resim")
        .arg(&fixed)
        .output()
        .expect("resim");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_bit_flipped_recording_is_read_up_to_the_damage_and_named() {
    let dir = temp_dir("bitflip");
    let rec_dir = dir.join("rec");
    let file = record_quietly(&rec_dir, &["--duration", "1s"]);
    let mut bytes = std::fs::read(&file).expect("read");
    // Flip one bit in the middle of the second chunk's compressed data (a
    // flip in an index record would leave the data intact and unnoticed).
    let mut at = 8;
    let mut chunks = 0;
    while at + 9 <= bytes.len() {
        let op = bytes[at];
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().expect("8 bytes")) as usize;
        if op == 0x06 {
            chunks += 1;
            if chunks == 2 {
                bytes[at + 9 + len * 3 / 4] ^= 0x10;
                break;
            }
        }
        at += 9 + len;
    }
    assert_eq!(chunks, 2, "the recording has at least two chunks");
    let flipped = dir.join("flipped.mcap");
    std::fs::write(&flipped, &bytes).expect("write");
    for verb in ["inspect", "resim", "recover"] {
        let o = launchsim().arg(verb).arg(&flipped).output().expect("runs");
        let all =
            String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
        assert!(!all.contains("panicked"), "{verb}: {all}");
        assert!(
            all.contains("ends early") || all.contains("damaged") || all.contains("differs"),
            "{verb} names the damage: {all}"
        );
    }
}

#[test]
fn bad_files_are_refused_with_a_clear_error() {
    let dir = temp_dir("badfiles");
    let empty = dir.join("empty.mcap");
    std::fs::write(&empty, b"").expect("write");
    let text = dir.join("text.mcap");
    std::fs::write(&text, b"not an mcap file at all").expect("write");
    let missing = dir.join("missing.mcap");
    for (f, want) in [
        (&empty, "the file is empty"),
        (&text, "no MCAP magic"),
        (&missing, "No such file"),
    ] {
        for verb in ["resim", "recover", "inspect"] {
            let o = launchsim().arg(verb).arg(f).output().expect("runs");
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(1), "{verb} {f:?}: {err}");
            assert!(
                err.contains(want) && !err.contains("panicked"),
                "{verb}: {err}"
            );
        }
    }
}

#[test]
fn replay_republishes_the_recorded_frames_unchanged_on_iceoryx2() {
    let dir = temp_dir("replay");
    let rec_dir = dir.join("rec");
    let file = record_quietly(&rec_dir, &["--duration", "1s", "--fire-at", "0.2s"]);
    let recorded = recordings::reader::read_file(&file).expect("read").frames;
    let prefix = iox_prefix("replay");
    let out = dir.join("replayed.hex");
    let mut py = python();
    py.arg(peer("iox_frames.py"))
        .arg(&out)
        .arg("800")
        .arg("3")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut py = spawn(py);
    let mut ev = launchsim();
    ev.args(["events", "--timeout", "5s", "--idle", "2s"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut ev = spawn(ev);
    // Sim time 0.1 s to 0.8 s at twice the speed: 701 frames. It starts held
    // until the subscriber is there (which creates OUT once subscribed): at
    // 2x the buffer and history of 256 frames last 128 ms, less than a busy
    // machine can take to start Python.
    let mut rp = launchsim();
    rp.args([
        "replay", "--no-ros", "--paused", "--rate", "2", "--start", "0.1s", "--end", "0.8s",
    ])
    .arg(&file)
    .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut rp = spawn(rp);
    wait_until(Duration::from_secs(30), "the Python subscriber", || {
        out.exists()
    });
    let o = launchsim()
        .arg("resume")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("client");
    let said =
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{said}");
    assert!(said.contains("resumed at tick 100"), "{said}");
    let (ok, rout, rerr) = output(rp.take());
    assert!(ok, "{rout}{rerr}");
    assert!(rout.contains("701 frames republished"), "{rout}");
    let (ok, pout, perr) = output(py.take());
    assert!(ok, "{pout}{perr}");
    // The recorded launch at 0.2 s is republished with its frame.
    let (ok, eout, eerr) = output(ev.take());
    assert!(ok, "{eout}{eerr}");
    assert!(
        eout.contains("applied tick 200 fire launch at 0.2s"),
        "{eout}"
    );
    assert!(eerr.contains("0 gap(s)"), "{eerr}");
    let got = frames_from_hex(&read(&out));
    let want: Vec<_> = recorded
        .iter()
        .filter(|f| (100..=800).contains(&f.tick))
        .collect();
    assert_eq!(got.len(), want.len(), "{pout}");
    for (g, w) in got.iter().zip(want) {
        assert_eq!(
            g, w,
            "tick {}: replayed frame differs from the recorded one",
            w.tick
        );
    }
    // An unknown topic and a bad rate are refused.
    let o = launchsim()
        .args(["replay", "--no-ros", "--topics", "/nope"])
        .arg(&file)
        .output()
        .expect("replay");
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--topics /nope: not in"));
    let o = launchsim()
        .args(["replay", "--no-ros", "--rate", "0"])
        .arg(&file)
        .output()
        .expect("replay");
    assert_eq!(o.status.code(), Some(1));
    // The platform setpoints are per-tick topics a replay can select.
    let o = launchsim()
        .args(["replay", "--no-ros", "--no-iceoryx", "--end", "0.05s"])
        .args(["--topics", "/launchsim/platform/pose_setpoint"])
        .arg(&file)
        .output()
        .expect("replay");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_replay_pauses_steps_and_resumes_on_command() {
    let dir = temp_dir("pause");
    let rec_dir = dir.join("rec");
    let file = record_quietly(&rec_dir, &["--duration", "1s"]);
    let prefix = iox_prefix("pause");
    let out = dir.join("replayed.hex");
    let mut py = python();
    py.arg(peer("iox_frames.py"))
        .arg(&out)
        .arg("1000")
        .arg("5")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut py = spawn(py);
    let mut rp = launchsim();
    rp.args(["replay", "--no-ros", "--paused", "--rate", "0.5"])
        .arg(&file)
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut rp = spawn(rp);
    // Held before the first frame until the subscriber is there (it creates
    // OUT once subscribed).
    wait_until(Duration::from_secs(30), "the Python subscriber", || {
        out.exists()
    });
    let cmd = |verb: &str| {
        let o = launchsim()
            .arg(verb)
            .env("LAUNCHSIM_IOX_PREFIX", &prefix)
            .output()
            .expect("client");
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr),
        )
    };
    let (code, text) = cmd("step");
    assert_eq!(code, Some(0), "step while held at the start: {text}");
    assert!(text.contains("stepped to tick 0"), "{text}");
    let (code, text) = cmd("resume");
    assert_eq!(code, Some(0), "{text}");
    std::thread::sleep(Duration::from_millis(200));
    let (code, text) = cmd("step");
    assert_eq!(code, Some(1), "step while playing: {text}");
    let (code, text) = cmd("pause");
    assert_eq!(code, Some(0), "{text}");
    let tick = |t: &str| -> u64 {
        t.split("tick ")
            .nth(1)
            .and_then(|r| r.split(|c: char| !c.is_ascii_digit()).next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("a tick in {t}"))
    };
    let held = tick(&text);
    let (code, s1) = cmd("step");
    assert_eq!(code, Some(0), "{s1}");
    let (code, s2) = cmd("step");
    assert_eq!(code, Some(0), "{s2}");
    assert_eq!((tick(&s1), tick(&s2)), (held, held + 1), "{s1} {s2}");
    let (code, text) = cmd("resume");
    assert_eq!(code, Some(0), "{text}");
    let (ok, rout, rerr) = output(rp.take());
    assert!(ok, "{rout}{rerr}");
    assert!(rout.contains("1000 frames republished"), "{rout}");
    let (ok, pout, perr) = output(py.take());
    assert!(ok, "{pout}{perr}");
    let ticks: Vec<u64> = frames_from_hex(&read(&out))
        .iter()
        .map(|f| f.tick)
        .collect();
    assert_eq!(ticks, (0..1000).collect::<Vec<u64>>());
}

#[test]
fn a_recorded_bm21_salvo_resimulates_bit_for_bit() {
    let dir = temp_dir("bm21rec");
    let rec_dir = dir.join("rec");
    let file = record_quietly(
        &rec_dir,
        &[
            "--profile",
            "bm21",
            "--duration",
            "2s",
            "--engage-at",
            "0s",
            "--fire-at",
            "0.2s",
            "--fire-at",
            "0.7s",
            "--fire-at",
            "1.2s",
        ],
    );
    let out = resim_ok(&file);
    // Frames and every round's impact (flown on the flight thread in the
    // run, flown again here) bit for bit.
    assert!(
        out.contains("2000 recorded frames") && out.contains("and 3 round impacts identical"),
        "{out}"
    );

    // The official readers decode the round events with their fields, and
    // they are the bits launchsim's own reader finds.
    let summary_path = dir.join("summary.json");
    let o = python()
        .arg(peer("mcap_check.py"))
        .arg(&file)
        .arg(&summary_path)
        .arg(dir.join("frames.hex"))
        .output()
        .expect("python");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read(&summary_path);
    let py: Vec<String> = s
        .lines()
        .filter_map(|l| {
            let l = l.trim().trim_end_matches(',').trim_matches('"');
            l.starts_with("round ").then(|| l.to_string())
        })
        .collect();
    let rec = recordings::reader::read_file(&file).expect("read");
    let ours: Vec<String> = round_lines(&rec.events);
    assert_eq!(py, ours);
    // Three exits (10) and three impacts (11): rounds 1-3 from tubes 1-3,
    // each leaving in the step that ends t_c = 0.121 s after its fire.
    assert_eq!(ours.len(), 6, "{ours:?}");
    let impacts: Vec<_> = rec.events.iter().filter(|e| e.kind == 11).collect();
    for (k, (e, fire)) in impacts.iter().zip([200u64, 700, 1200]).enumerate() {
        assert_eq!((e.shot, e.tube), (k as u32 + 1, k as u32 + 1));
        assert_eq!(e.tick, fire + 120);
        // 15.4 km at 25° from the firing table (seed 001), the launcher's
        // motion moving it by well under a percent.
        assert!((e.range_m - 15_400.0).abs() < 300.0, "{}", e.range_m);
        assert!(e.deviation_m.abs() < 50.0, "{}", e.deviation_m);
        assert!(e.time_of_flight_s > 30.0 && e.time_of_flight_s < 60.0);
        assert!(e.text.contains("range"), "{}", e.text);
    }

    // One bit of the second round's recorded range: resim names it.
    let err = resim_tampered(&file, impacts[1].range_m);
    assert!(
        err.contains("round 2 (exit tick 820) differs: range_m"),
        "{err}"
    );
}

#[test]
fn a_recorded_program_at_its_own_laying_resimulates_bit_for_bit() {
    let dir = temp_dir("bm21laid");
    let rec_dir = dir.join("rec");
    let file = record_quietly(
        &rec_dir,
        &[
            "--profile",
            "bm21",
            "--duration",
            "2.6s",
            "--program-at",
            "five-far@0.2s",
        ],
    );
    // The launches' events carry their laying (1: five-far's), which is
    // what lets the re-simulation fire them the same way.
    let rec = recordings::reader::read_file(&file).expect("read");
    let applied: Vec<u64> = rec
        .events
        .iter()
        .filter(|e| e.kind == 2)
        .map(|e| e.count)
        .collect();
    assert_eq!(applied, [1; 5], "{:?}", rec.events);
    let out = resim_ok(&file);
    assert!(
        out.contains("2600 recorded frames") && out.contains("and 5 round impacts identical"),
        "{out}"
    );
}

#[test]
fn a_recording_from_before_the_round_events_still_reads() {
    // The fuzz seed was recorded in session 2, with LaunchEvent v1 (no
    // round fields): its schema says so and the reader decodes it as such.
    let seed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus/read_recording/seed.mcap");
    let rec = recordings::reader::read_file(&seed).expect("read");
    assert_eq!(rec.damage, None);
    assert_eq!(rec.events.len(), 4, "{:?}", rec.events);
    assert!(rec.events.iter().all(|e| e.range_m == 0.0 && e.tube == 0));
    assert!(
        rec.events.iter().any(|e| e.text.contains("launch")),
        "{:?}",
        rec.events
    );
}

#[test]
fn a_run_without_flights_resimulates_and_says_it_flew_nothing() {
    let dir = temp_dir("noflights");
    let rec_dir = dir.join("rec");
    let file = record_quietly(
        &rec_dir,
        &[
            "--profile",
            "bm21",
            "--duration",
            "1s",
            "--fire-at",
            "0.2s",
            "--no-flights",
        ],
    );
    let rec = recordings::reader::read_file(&file).expect("read");
    assert_eq!(
        rec.metadata["launchsim"].get("flights").map(String::as_str),
        Some("off")
    );
    // The exit is reported, no impact.
    let kinds: Vec<u8> = rec
        .events
        .iter()
        .map(|e| e.kind)
        .filter(|k| *k >= 10)
        .collect();
    assert_eq!(kinds, [10]);
    let out = resim_ok(&file);
    assert!(
        out.contains("1000 recorded frames (ticks 0 to 999) and 1 round exits identical"),
        "{out}"
    );
}

#[test]
fn a_split_recording_has_complete_parts_each_of_which_resimulates() {
    let dir = temp_dir("split");
    let rec_dir = dir.join("rec");
    let o = launchsim()
        .args([
            "run",
            "--no-ros",
            "--no-iceoryx",
            "--no-rt",
            "--max-late",
            "10000",
            "--duration",
            "3.5s",
            "--engage-at",
            "0s",
            "--fire-at",
            "0.5s",
            "--fire-at",
            "2.2s",
            "--split-every",
            "1s",
            "--record-dir",
            rec_dir.to_str().expect("utf8"),
        ])
        .output()
        .expect("run");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("recording split into 4 files"), "{out}");
    let mut parts: Vec<_> = std::fs::read_dir(&rec_dir)
        .expect("dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    parts.sort();
    assert_eq!(parts.len(), 4, "{parts:?}");
    let first = parts
        .iter()
        .find(|p| !p.to_string_lossy().contains(".part"))
        .expect("first part")
        .clone();
    let mut frames = 0;
    for k in 1..=4u32 {
        let p = recordings::recorder::part_path(&first, k);
        let rec = recordings::reader::read_file(&p).expect("read");
        assert!(rec.complete && rec.damage.is_none(), "{p:?}");
        // Every part starts on a multiple of the split and is 1 s long, the last 0.5 s.
        let (a, b) = (rec.frames[0].tick, rec.frames[rec.frames.len() - 1].tick);
        assert_eq!(a, (k as u64 - 1) * 1000, "{p:?}");
        assert_eq!(b, (k as u64 * 1000).min(3500) - 1, "{p:?}");
        frames += rec.frames.len();
        // The official indexed reader opens each.
        let o = python()
            .arg(peer("mcap_count.py"))
            .arg("indexed")
            .arg(&p)
            .output()
            .expect("python");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // Each part re-simulates bit for bit, from the run's start.
        let text = resim_ok(&p);
        assert!(text.contains(&format!("ticks {a} to {b}")), "{k}: {text}");
    }
    assert_eq!(frames, 3500);
    // A later part without the earlier ones says what it needs.
    std::fs::remove_file(&first).expect("rm");
    let o = launchsim()
        .arg("resim")
        .arg(recordings::recorder::part_path(&first, 3))
        .output()
        .expect("resim");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("needs part 1"), "{err}");
}
