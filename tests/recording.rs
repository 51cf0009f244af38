//! Every paced run is recorded to MCAP: the official Python readers (`mcap`,
//! `mcap-ros2-support`) open the file, decode every message and find the
//! ROS 2 messages equal to the raw frames of the same stamp; the metadata
//! and the attached profile describe the run; and re-simulating the
//! recorded commands offline gives the recorded frames bit for bit.

mod common;

use common::*;
use rt_core::command::{CommandKind, Handoff, StampedCommand};
use rt_core::executive::RunLog;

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
        "--record-dir",
        rec_dir.to_str().expect("utf8"),
    ])
    .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut drv = spawn(drv);
    wait_for_driver(&prefix);
    for (args, code) in [
        (&["fire", "--program", "pair"][..], 0),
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
    let files: Vec<_> = std::fs::read_dir(&rec_dir)
        .expect("recording dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let file = &files[0];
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
        "/launchsim/motion_frame",
    ] {
        assert!(s.contains(&format!("\"{topic}\": 3000")), "{topic}: {s}");
    }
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
            let kind = match ck as u32 {
                bridges::wire::command_kind::ABORT => CommandKind::Abort,
                bridges::wire::command_kind::RESET => CommandKind::Reset,
                _ => CommandKind::Fire,
            };
            log.commands.push(StampedCommand {
                tick,
                kind,
                id: log.commands.len() as u64,
            });
        }
    }
    assert_eq!(log.commands.len(), 3, "0.5 s and the pair: {s}");
    let motion_profiles::ModelProfile::Mfu(p) =
        motion_profiles::load("mfu").expect("profile").model;
    let model = motion_profiles::mfu::MfuModel::new(&p, 1_000_000).expect("model");
    let mut exec = rt_core::Executive::new(model, 2999, None, Handoff::new(64));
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
