//! ROS 2 end to end against a real peer: a Python Cyclone DDS participant
//! using the ROS 2 wire names (`rt/...` topics, `sensor_msgs::msg::dds_::Imu_`
//! and friends, the `rq/`/`rr/` topics of a service as rmw_cyclonedds lays
//! them out) receives `~/truck/imu`, `~/launcher/imu`, `~/truck/accel`,
//! `~/truck/twist`, `~/events` and `/diagnostics` and decodes every field
//! equal to the frame launchsim computed for the same tick (matched by header
//! stamp against a Python iceoryx2 subscriber's frames); calls `~/fire`, and
//! the launch happens; sends programs on `~/command`, one of them bad.
//! Runs only inside a loopback-only network namespace (scripts/netns-run).

mod common;

use std::collections::HashMap;

use bridges::ros::{ROS_SERVICE_SENDER, ROS_TOPIC_SENDER, rotate};
use bridges::wire::{event_kind, reason};
use common::*;
use rt_core::MotionFrame;

/// A Python Cyclone DDS peer running `script` (tests/peers), pinned to lo
/// and to `domain`; the caller adds its arguments.
fn cyclone_peer(script: &str, domain: &str) -> std::process::Command {
    let mut c = python();
    c.arg(peer(script))
        .env("PYTHONPATH", peer(""))
        .env(
            "CYCLONEDDS_URI",
            format!("file://{}", peer("cyclonedds-lo.xml").display()),
        )
        .env("ROS_DOMAIN_ID", domain);
    c
}

/// A JSON field of the peer's flat output, found by key (the peer writes one
/// object per line with known keys; values are numbers, strings, booleans or
/// arrays of hex-float strings).
fn field<'a>(line: &'a str, key: &str) -> &'a str {
    let pat = format!("\"{key}\": ");
    let start = line.find(&pat).unwrap_or_else(|| panic!("{key} in {line}")) + pat.len();
    let rest = &line[start..];
    let end = if rest.starts_with('[') {
        rest.find(']').expect("]") + 1
    } else if let Some(s) = rest.strip_prefix('"') {
        s.find('"').expect("\"") + 2
    } else {
        rest.find([',', '}']).expect("end")
    };
    &rest[..end]
}

fn hex_f64(s: &str) -> f64 {
    let s = s.trim().trim_matches('"');
    let (neg, s) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s),
    };
    let s = s.strip_prefix("0x").expect("0x");
    let (mant, exp) = s.split_once('p').expect("p");
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let mut m = u64::from_str_radix(int, 16).expect("int") as f64;
    let mut scale = 1.0 / 16.0;
    for c in frac.chars() {
        m += c.to_digit(16).expect("hex") as f64 * scale;
        scale /= 16.0;
    }
    let v = m * 2f64.powi(exp.parse::<i32>().expect("exp"));
    if neg { -v } else { v }
}

fn floats(s: &str) -> Vec<f64> {
    s.trim_matches(['[', ']'])
        .split(',')
        .filter(|x| !x.trim().is_empty())
        .map(hex_f64)
        .collect()
}

fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn a_cyclone_dds_peer_decodes_every_field_and_fires_through_the_service() {
    assert_loopback_only_namespace();
    let test = "ros_e2e";
    let prefix = iox_prefix(test);
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let frames_file = dir.join("frames.hex");

    let mut iox = python();
    iox.arg(peer("iox_frames.py"))
        .arg(&frames_file)
        .arg("4000")
        .arg("3")
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut iox = spawn(iox);
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args([
        "listen",
        dir.to_str().expect("utf8"),
        "7",
        "--fire-after",
        "1",
        "--command-after",
        "1.3",
    ]);
    let mut ros = spawn(ros);
    // Cyclone is up before the driver starts publishing.
    std::thread::sleep(std::time::Duration::from_millis(800));
    let mut drv = launchsim();
    drv.args([
        "run",
        "--no-rt",
        "--max-late",
        "10000",
        "--duration",
        "4s",
        "--fire-at",
        "0.5s",
        // The iceoryx2 peer sees every frame from tick 0.
        "--wait-subscribers",
        "1",
    ])
    .env("LAUNCHSIM_IOX_PREFIX", &prefix)
    .env("ROS_DOMAIN_ID", &domain);
    let mut drv = spawn(drv);
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "driver: {dout}{derr}");
    let (ok, rout, rerr) = output(ros.take());
    assert!(ok, "ros peer: {rout}{rerr}");
    let (ok, iout, ierr) = output(iox.take());
    assert!(ok, "iox peer: {iout}{ierr}");

    let frames: Vec<MotionFrame> = frames_from_hex(&read(&frames_file));
    assert_eq!(frames.len(), 4000, "{iout}");
    let by_stamp: HashMap<i64, &MotionFrame> = frames.iter().map(|f| (f.wall_time_ns, f)).collect();

    // Imu of both bodies: every field equal to the frame of its stamp.
    for (file, frame_id, body) in [
        ("truck_imu", "launchsim_truck_body", 0),
        ("launcher_imu", "launchsim_launcher", 1),
    ] {
        let text = read(&dir.join(format!("{file}.jsonl")));
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines.len() >= 2000,
            "{file}: only {} of 4000 samples",
            lines.len()
        );
        for l in &lines {
            let stamp: i64 = field(l, "stamp").parse().expect("stamp");
            let f = by_stamp
                .get(&stamp)
                .unwrap_or_else(|| panic!("no frame stamped {stamp}"));
            let b = if body == 0 { &f.truck } else { &f.launcher };
            assert_eq!(field(l, "frame_id"), format!("\"{frame_id}\""));
            assert!(
                same(&floats(field(l, "orientation")), &b.orientation_xyzw),
                "{l}"
            );
            assert!(
                same(
                    &floats(field(l, "angular_velocity")),
                    &b.angular_velocity_rad_per_s
                ),
                "{l}"
            );
            assert!(
                same(
                    &floats(field(l, "linear_acceleration")),
                    &b.specific_force_m_per_s2
                ),
                "{l}"
            );
            let cov = field(l, "covariances");
            assert!(
                cov.trim_matches(['[', ']'])
                    .split(',')
                    .all(|c| c.trim() == "0.0"),
                "{cov}"
            );
        }
    }
    // AccelStamped and TwistStamped in the vehicle frame.
    for (file, accel) in [("truck_accel", true), ("truck_twist", false)] {
        let text = read(&dir.join(format!("{file}.jsonl")));
        assert!(text.lines().count() >= 2000, "{file}");
        for l in text.lines() {
            let stamp: i64 = field(l, "stamp").parse().expect("stamp");
            let b = &by_stamp[&stamp].truck;
            assert_eq!(field(l, "frame_id"), "\"launchsim_vehicle\"");
            let (want_lin, want_ang) = if accel {
                (
                    b.acceleration_m_per_s2,
                    rotate(b.orientation_xyzw, b.angular_acceleration_rad_per_s2),
                )
            } else {
                (
                    b.velocity_m_per_s,
                    rotate(b.orientation_xyzw, b.angular_velocity_rad_per_s),
                )
            };
            assert!(same(&floats(field(l, "linear")), &want_lin), "{l}");
            assert!(same(&floats(field(l, "angular")), &want_ang), "{l}");
        }
    }

    // ~/fire answered with success, and the launch is in the frames.
    let reply = read(&dir.join("fire_reply.jsonl"));
    assert_eq!(reply.lines().count(), 1, "{reply} {rout}");
    assert_eq!(field(&reply, "success"), "true", "{reply}");
    assert!(field(&reply, "message").contains("launch at"), "{reply}");
    assert_eq!(
        field(&reply, "seq"),
        "1",
        "the reply echoes the request header"
    );

    // Events: contiguous sequence numbers, the service's launch, the topic's
    // program (two shots) and its rejected bad command.
    let events = read(&dir.join("events.jsonl"));
    let ev: Vec<&str> = events.lines().collect();
    let seqs: Vec<u64> = ev
        .iter()
        .map(|l| field(l, "seq").parse().expect("seq"))
        .collect();
    assert!(!seqs.is_empty(), "no events: {rout}");
    for w in seqs.windows(2) {
        assert_eq!(w[1], w[0] + 1, "event lost between {} and {}", w[0], w[1]);
    }
    let has = |kind: u32, sender: u64, req: Option<u64>| {
        ev.iter()
            .filter(|l| {
                field(l, "kind").parse::<u32>().ok() == Some(kind)
                    && field(l, "sender").parse::<u64>().ok() == Some(sender)
                    && req.is_none_or(|r| field(l, "request_id").parse::<u64>().ok() == Some(r))
            })
            .count()
    };
    assert_eq!(
        has(event_kind::APPLIED, ROS_SERVICE_SENDER, None),
        1,
        "{events}"
    );
    assert_eq!(
        has(event_kind::ACCEPTED, ROS_TOPIC_SENDER, Some(77)),
        2,
        "{events}"
    );
    assert_eq!(
        has(event_kind::APPLIED, ROS_TOPIC_SENDER, Some(77)),
        2,
        "{events}"
    );
    let bad: Vec<&&str> = ev
        .iter()
        .filter(|l| field(l, "request_id") == "78")
        .collect();
    assert_eq!(bad.len(), 1, "{events}");
    assert_eq!(
        field(bad[0], "kind").parse::<u32>().ok(),
        Some(event_kind::REJECTED)
    );
    assert_eq!(
        field(bad[0], "reason").parse::<u32>().ok(),
        Some(reason::BAD_TIME)
    );
    assert_eq!(
        frames.last().map(|f| f.shot_index),
        Some(4),
        "0.5 s, ~/fire, pair"
    );

    // /diagnostics at 1 Hz with the four statuses.
    let diag = read(&dir.join("diagnostics.jsonl"));
    assert!(diag.lines().count() >= 2, "{diag}");
    for name in [
        "launchsim: loop",
        "launchsim: commands",
        "launchsim: handoffs",
        "launchsim: platform",
    ] {
        assert!(diag.contains(name), "{name}: {diag}");
    }
    assert!(diag.contains("\"wake-up latency p99 [us]\""), "{diag}");
    assert!(diag.contains("\"watchdog parks\""), "{diag}");
}

#[test]
fn name_namespace_domain_and_decimation_are_honoured_and_a_killed_reader_does_not_stop_the_loop() {
    assert_loopback_only_namespace();
    let test = "ros_names";
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args(["listen", dir.to_str().expect("utf8"), "5"])
        .env("LAUNCHSIM_ROS_NODE", "/trainer/bay2");
    let mut ros = spawn(ros);
    // A second reader of the same topics, killed with SIGKILL mid-run.
    let doomed_dir = temp_dir("ros_names_doomed");
    let mut doomed = cyclone_peer("ros_peer.py", &domain);
    doomed
        .args(["listen", doomed_dir.to_str().expect("utf8"), "30"])
        .env("LAUNCHSIM_ROS_NODE", "/trainer/bay2");
    let mut doomed = spawn(doomed);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let mut drv = launchsim();
    drv.args([
        "run",
        "--no-rt",
        "--max-late",
        "10000",
        "--no-iceoryx",
        "--duration",
        "3s",
        "--ros-namespace",
        "/trainer",
        "--ros-node-name",
        "bay2",
        "--ros-decimation",
        "10",
        "--ros-domain-id",
        &domain,
    ]);
    let mut drv = spawn(drv);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let mut d = doomed.take();
    d.kill().expect("kill -9 the reader");
    let _ = d.wait();
    let (ok, out, err) = output(drv.take());
    assert!(ok, "driver: {out}{err}");
    assert!(
        out.contains("ticks 3000") && out.contains("dropped 0"),
        "{out}"
    );
    assert!(out.contains("300 frames published of 3000 taken"), "{out}");
    let (ok, rout, rerr) = output(ros.take());
    assert!(ok, "{rout}{rerr}");
    let imu = read(&dir.join("truck_imu.jsonl"));
    let stamps: Vec<i64> = imu
        .lines()
        .map(|l| field(l, "stamp").parse().expect("stamp"))
        .collect();
    assert!(
        stamps.len() >= 150 && stamps.len() <= 300,
        "{} samples",
        stamps.len()
    );
    // Every 10th tick: consecutive samples are 10 ms apart (nominally).
    let spacing = (stamps[stamps.len() - 1] - stamps[0]) as f64 / (stamps.len() - 1) as f64;
    assert!((spacing - 10e6).abs() < 2e6, "mean spacing {spacing} ns");
    let diag = read(&dir.join("diagnostics.jsonl"));
    assert!(
        diag.contains("launchsim: loop"),
        "/diagnostics stays absolute: {diag}"
    );
}

#[test]
fn replay_republishes_a_recording_on_ros_2_with_the_recorded_values() {
    assert_loopback_only_namespace();
    let test = "ros_replay";
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let rec_dir = dir.join("rec");
    let file = record_quietly(&rec_dir, &["--duration", "1s", "--fire-at", "0.2s"]);
    let recorded = recordings::reader::read_file(&file).expect("read").frames;
    let by_stamp: HashMap<i64, &MotionFrame> =
        recorded.iter().map(|f| (f.wall_time_ns, f)).collect();
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args(["listen", dir.to_str().expect("utf8"), "4"]);
    let mut ros = spawn(ros);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let o = launchsim()
        .args(["replay", "--no-iceoryx", "--ros-domain-id", &domain])
        .args(["--topics", "/launchsim/truck/imu,/launchsim/truck/accel"])
        .arg(&file)
        .output()
        .expect("replay");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, rout, rerr) = output(ros.take());
    assert!(ok, "{rout}{rerr}");
    assert!(
        read(&dir.join("launcher_imu.jsonl")).is_empty(),
        "--topics leaves it out"
    );
    assert!(
        read(&dir.join("truck_twist.jsonl")).is_empty(),
        "--topics leaves it out"
    );
    assert!(!read(&dir.join("truck_accel.jsonl")).is_empty());
    let imu = read(&dir.join("truck_imu.jsonl"));
    assert!(
        imu.lines().count() >= 500,
        "{} samples",
        imu.lines().count()
    );
    for l in imu.lines() {
        let stamp: i64 = field(l, "stamp").parse().expect("stamp");
        let f = by_stamp
            .get(&stamp)
            .unwrap_or_else(|| panic!("no recorded frame stamped {stamp}"));
        assert!(
            same(&floats(field(l, "orientation")), &f.truck.orientation_xyzw),
            "{l}"
        );
        assert!(
            same(
                &floats(field(l, "linear_acceleration")),
                &f.truck.specific_force_m_per_s2
            ),
            "{l}"
        );
    }
}

#[test]
fn a_replay_pauses_and_resumes_through_ros_2_services() {
    assert_loopback_only_namespace();
    let test = "ros_pause";
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let rec_dir = dir.join("rec");
    let file = record_quietly(&rec_dir, &["--duration", "2s"]);
    let replies = dir.join("replies.jsonl");
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args(["calls", replies.to_str().expect("utf8"), "6"])
        .args(["step@0.2", "pause@0.4", "step@0.8", "resume@1.2"]);
    let mut ros = spawn(ros);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let o = launchsim()
        .args(["replay", "--no-iceoryx", "--ros-domain-id", &domain])
        .arg(&file)
        .output()
        .expect("replay");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, rout, rerr) = output(ros.take());
    assert!(ok, "{rout}{rerr}");
    let r = read(&replies);
    let lines: Vec<&str> = r.lines().collect();
    assert_eq!(lines.len(), 4, "{r}");
    assert!(
        lines[0].contains("\"step\"") && lines[0].contains("\"success\": false"),
        "{r}"
    );
    assert!(
        lines[1].contains("\"pause\"") && lines[1].contains("paused before tick"),
        "{r}"
    );
    assert!(
        lines[2].contains("\"step\"") && lines[2].contains("stepped to tick"),
        "{r}"
    );
    assert!(
        lines[3].contains("\"resume\"") && lines[3].contains("\"success\": true"),
        "{r}"
    );
}

#[test]
fn the_recording_holds_the_bytes_published_on_ros_2() {
    assert_loopback_only_namespace();
    let test = "ros_bytes";
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let rec_dir = dir.join("rec");
    let mut peer_proc = cyclone_peer("ros_bytes.py", &domain);
    peer_proc.arg("5").arg(&rec_dir);
    let mut peer_proc = spawn(peer_proc);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let o = launchsim()
        .args([
            "run",
            "--no-rt",
            "--no-iceoryx",
            "--max-late",
            "10000",
            "--duration",
            "2s",
        ])
        .args(["--fire-at", "0.5s", "--ros-domain-id", &domain])
        .args(["--record-dir", rec_dir.to_str().expect("utf8")])
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, out, err) = output(peer_proc.take());
    assert!(ok, "{out}{err}");
    let n: Vec<u64> = out
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    assert_eq!(n.len(), 3, "{out}");
    assert!(n[0] >= 1000, "{out}");
    assert_eq!(n[1], 0, "{out}{err}");
    assert_eq!(
        n[0], n[2],
        "every received message is in the recording: {out}"
    );
}

#[test]
fn platform_setpoints_reach_a_ros_2_peer_and_engage_park_estop_work_through_services() {
    assert_loopback_only_namespace();
    let test = "ros_platform";
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let rec_dir = dir.join("rec");
    let out_dir = dir.join("peer");
    std::fs::create_dir_all(&out_dir).expect("dir");
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args(["platform", out_dir.to_str().expect("utf8"), "7"])
        .args(["engage@0.3", "estop@3.0", "engage@3.1", "park@3.3"]);
    let mut ros = spawn(ros);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let o = launchsim()
        .args([
            "run",
            "--no-rt",
            "--no-iceoryx",
            "--max-late",
            "10000",
            "--duration",
            "5s",
        ])
        .args(["--fire-at", "2.8s", "--ros-domain-id", &domain])
        .args(["--record-dir", rec_dir.to_str().expect("utf8")])
        .output()
        .expect("run");
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, pout, perr) = output(ros.take());
    assert!(ok, "{pout}{perr}");

    // Replies: engage applied, e-stop applied, engage refused during the
    // e-stop, park (a no-op while e-stopping) applied.
    let r = read(&out_dir.join("replies.jsonl"));
    let lines: Vec<&str> = r.lines().collect();
    assert_eq!(lines.len(), 4, "{r}");
    assert!(
        lines[0].contains("\"engage\"") && lines[0].contains("\"success\": true"),
        "{r}"
    );
    assert!(
        lines[1].contains("\"estop\"") && lines[1].contains("\"success\": true"),
        "{r}"
    );
    assert!(
        lines[2].contains("\"engage\"")
            && lines[2].contains("\"success\": false")
            && lines[2].contains("e-stop in progress"),
        "{r}"
    );
    assert!(
        lines[3].contains("\"park\"") && lines[3].contains("\"success\": true"),
        "{r}"
    );

    // Every pose and actuator command received equals the recorded frame's
    // setpoint bit for bit (matched by stamp; actuator commands carry no
    // header, so they are matched by value against the frames' lengths).
    let file = one_file(&rec_dir);
    let rec = recordings::reader::read_file(&file).expect("recording");
    let by_stamp: HashMap<i64, &MotionFrame> =
        rec.frames.iter().map(|f| (f.wall_time_ns, f)).collect();
    let poses = read(&out_dir.join("pose.jsonl"));
    let mut n = 0;
    let mut states = std::collections::BTreeSet::new();
    for line in poses.lines() {
        let stamp: i64 = field(line, "stamp").parse().expect("stamp");
        let f = by_stamp.get(&stamp).expect("a recorded frame at the stamp");
        let p = &f.platform;
        let want: Vec<f64> = p
            .position_m
            .iter()
            .chain(&p.orientation_xyzw)
            .copied()
            .collect();
        let mut got = floats(field(line, "position"));
        got.extend(floats(field(line, "orientation")));
        assert!(same(&got, &want), "tick {}: {got:?} vs {want:?}", f.tick);
        assert_eq!(field(line, "frame_id"), "\"launchsim_platform_base\"");
        states.insert(p.state);
        n += 1;
    }
    assert!(n >= 1000, "{n} poses");
    assert!(
        states.contains(&2) && states.contains(&4),
        "active and e-stop seen: {states:?}"
    );
    let lengths: std::collections::HashSet<Vec<u64>> = rec
        .frames
        .iter()
        .map(|f| {
            f.platform
                .actuator_length_m
                .iter()
                .map(|x| x.to_bits())
                .collect()
        })
        .collect();
    let acts = read(&out_dir.join("actuators.jsonl"));
    let mut m = 0;
    for line in acts.lines() {
        let got: Vec<u64> = floats(field(line, "data"))
            .iter()
            .map(|x| x.to_bits())
            .collect();
        assert_eq!(got.len(), 6);
        assert!(
            lengths.contains(&got),
            "actuator command {got:?} is a recorded setpoint"
        );
        m += 1;
    }
    assert!(m >= 1000, "{m} actuator commands");
    // The twist's angular part is the angular velocity of the Euler rates.
    let twists = read(&out_dir.join("twist.jsonl"));
    for line in twists.lines().step_by(97) {
        let stamp: i64 = field(line, "stamp").parse().expect("stamp");
        let f = by_stamp[&stamp];
        let (w, _) = bridges::ros::convert::euler_to_angular(
            f.platform.rpy_rad,
            f.platform.rpy_rate_rad_per_s,
            f.platform.rpy_acceleration_rad_per_s2,
        );
        assert!(same(&floats(field(line, "angular")), &w));
        assert!(same(
            &floats(field(line, "linear")),
            &f.platform.velocity_m_per_s
        ));
    }
    assert!(stdout.contains("e-stop"), "{stdout}");
}

/// A driver run (`launchsim run … ARGS`, recording) with a Cyclone DDS peer
/// listening to `~/events`: the round lines the peer decoded, the
/// recording's own, the driver's stdout and the recording.
fn rounds_over_ros(
    test: &str,
    args: &[&str],
) -> (
    Vec<String>,
    Vec<String>,
    String,
    recordings::reader::Recording,
) {
    assert_loopback_only_namespace();
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let rec_dir = dir.join("rec");
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args(["listen", dir.to_str().expect("utf8"), "6"]);
    let mut ros = spawn(ros);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let o = launchsim()
        .args(["run", "--no-rt", "--no-iceoryx", "--max-late", "10000"])
        .args(args)
        .args(["--ros-domain-id", &domain])
        .args(["--record-dir", rec_dir.to_str().expect("utf8")])
        .output()
        .expect("run");
    let dout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{dout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (ok, rout, rerr) = output(ros.take());
    assert!(ok, "ros peer: {rout}{rerr}");
    // What the peer decoded from ~/events, against the recording's events.
    let got: Vec<String> = read(&dir.join("events.jsonl"))
        .lines()
        .filter(|l| l.contains("\"round\": "))
        .map(|l| field(l, "round").trim_matches('"').to_string())
        .collect();
    let rec = recordings::reader::read_file(&one_file(&rec_dir)).expect("read");
    let want: Vec<String> = round_lines(&rec.events);
    (got, want, dout, rec)
}

#[test]
fn a_cyclone_dds_peer_receives_each_rounds_exit_and_impact_as_recorded() {
    let (got, want, dout, rec) = rounds_over_ros(
        "ros_rounds",
        &[
            "--profile",
            "bm21",
            "--duration",
            "2.5s",
            "--program-at",
            "five-far@0.2s",
        ],
    );
    // Five shots (0.2-2.2 s) leave in the run: five exits, five impacts.
    assert_eq!(want.len(), 10, "{dout}");
    assert_eq!(got, want);
    // Laid at 45° straight ahead (five-far): near the longest range.
    let impacts: Vec<_> = rec.events.iter().filter(|e| e.kind == 11).collect();
    assert!(impacts.iter().all(|e| e.range_m > 18_500.0), "{impacts:?}");
}

#[test]
fn a_cyclone_dds_peer_receives_an_ags17_bursts_rounds_as_recorded() {
    let (got, want, dout, _) = rounds_over_ros(
        "ros_ags17",
        &[
            "--profile",
            "ags17",
            "--duration",
            "2s",
            "--program-at",
            "burst-5@0.3s",
            "--fire-at",
            "1.5s",
        ],
    );
    // A burst of five and a single shot: six exits, no flights.
    assert_eq!(want.len(), 6, "{dout}");
    assert_eq!(got, want);
}

#[test]
fn a_ros_2_peer_switches_the_ww4_isolation_through_its_service_and_resim_follows() {
    assert_loopback_only_namespace();
    let test = "ros_isolation";
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let rec_dir = dir.join("rec");
    let replies = dir.join("replies.jsonl");
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args(["calls", replies.to_str().expect("utf8"), "6"])
        .args([
            "set_isolation=active:-1,-1,-0.7,-0.7@0.8",
            "set_isolation=active:-1,-1,1.5,1.5@1.2",
            "set_isolation=hybrid@1.4",
            "set_isolation=off-faulted@1.6",
        ]);
    let mut ros = spawn(ros);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let o = launchsim()
        .args([
            "run",
            "--profile",
            "ww4",
            "--no-rt",
            "--no-iceoryx",
            "--max-late",
            "10000",
            "--duration",
            "4s",
        ])
        .args(["--fire-at", "0.3s", "--fire-at", "3.2s"])
        .args(["--ros-domain-id", &domain])
        .args(["--record-dir", rec_dir.to_str().expect("utf8")])
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, pout, perr) = output(ros.take());
    assert!(ok, "{pout}{perr}");
    let r = read(&replies);
    let lines: Vec<&str> = r.lines().collect();
    assert_eq!(lines.len(), 4, "{r}");
    assert!(
        lines[0].contains("\"success\": true")
            && lines[0].contains("isolation active, k_s1 -1/-1, k_s2 -0.7/-0.7"),
        "{r}"
    );
    assert!(
        lines[1].contains("\"success\": false") && lines[1].contains("unstable"),
        "{r}"
    );
    assert!(
        lines[2].contains("\"success\": false") && lines[2].contains("isolation mode 'hybrid'"),
        "{r}"
    );
    assert!(
        lines[3].contains("\"success\": true") && lines[3].contains("isolation off-faulted"),
        "{r}"
    );
    let file = one_file(&rec_dir);
    let out = resim_ok(&file);
    assert!(
        out.contains("4000 recorded frames") && out.contains("2 round impacts identical"),
        "{out}"
    );
}

/// The recording directory on a 3 MB file system of its own (a tmpfs in a
/// private mount namespace, `unshare -m`) that fills up mid-run: the loop and
/// the bridges run on to the end, the recorder stops below its low-water mark
/// with a complete file (the indexed reader opens it, it re-simulates bit for
/// bit up to where it stops), says so in the summary and as an ERROR on
/// `/diagnostics`, and counts the frames it did not record.
#[test]
fn a_recording_disk_that_fills_up_mid_run_leaves_a_complete_file_and_an_error() {
    assert_loopback_only_namespace();
    let test = "ros_disk_full";
    let domain = ros_domain(test).to_string();
    let dir = temp_dir(test);
    let mnt = dir.join("small");
    std::fs::create_dir_all(&mnt).expect("mount point");
    let copy = dir.join("copy.mcap");
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args(["listen", dir.to_str().expect("utf8"), "12"]);
    let mut ros = spawn(ros);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let script = format!(
        "set -e; mount -t tmpfs -o size=3m none '{m}'; \
         '{ls}' run --no-rt --no-iceoryx --max-late 10000 --duration 10s --engage-at 0s --fire-at 1s \
           --record-dir '{m}/rec'; \
         cp '{m}'/rec/*.mcap '{c}'",
        m = mnt.display(),
        ls = env!("CARGO_BIN_EXE_launchsim"),
        c = copy.display()
    );
    // Root may mount in a new mount namespace; anyone else in a user namespace too.
    let mut sh = std::process::Command::new("unshare");
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } == 0 {
        sh.args(["-m", "--propagation", "private"]);
    } else {
        sh.args(["-rm", "--propagation", "private"]);
    }
    let o = sh
        .args(["sh", "-c", &script])
        .env("ROS_DOMAIN_ID", &domain)
        .output()
        .expect("unshare");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // The loop ran to its end.
    let ticks: u64 = out
        .lines()
        .find_map(|l| l.strip_prefix("  ticks "))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .expect("ticks");
    let dropped: u64 = out
        .lines()
        .find_map(|l| l.split(" dropped ").nth(1))
        .and_then(|t| t.trim().parse().ok())
        .expect("dropped");
    assert_eq!(ticks + dropped, 10_000, "{out}");
    assert!(out.contains("recording STOPPED before the end: "), "{out}");
    assert!(out.contains("free on"), "{out}");
    let recorded: u64 = out
        .lines()
        .find_map(|l| l.strip_prefix("recording: "))
        .and_then(|l| l.split(" (").nth(1))
        .and_then(|l| l.split(' ').next())
        .and_then(|t| t.parse().ok())
        .expect("frames recorded");
    let not_recorded: u64 = out
        .lines()
        .find_map(|l| {
            l.split(", ")
                .last()?
                .strip_suffix(" frames after it not recorded")
        })
        .and_then(|t| t.parse().ok())
        .expect("frames not recorded");
    assert!(recorded > 1000 && not_recorded > 1000, "{out}");
    assert_eq!(recorded + not_recorded, ticks, "{out}");
    // Complete: the indexed reader opens it, every frame re-simulates.
    let o = python()
        .arg(peer("mcap_count.py"))
        .arg("indexed")
        .arg(&copy)
        .output()
        .expect("python");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = resim_ok(&copy);
    assert!(
        text.contains(&format!("{recorded} recorded frames")),
        "{text}"
    );
    // /diagnostics said so, as an ERROR of the recorder.
    let (ok, pout, perr) = output(ros.take());
    assert!(ok, "{pout}{perr}");
    let diags = read(&dir.join("diagnostics.jsonl"));
    assert!(
        diags.lines().any(|l| l
            .contains("\"name\": \"launchsim: recorder\", \"message\": \"recording stopped: ")
            && l.contains("\"level\": 2, \"name\": \"launchsim: recorder\"")),
        "{}",
        diags.lines().last().unwrap_or("no diagnostics")
    );
}

/// `--no-ros-commands`: the node offers no service and reads no `~/command`;
/// a peer's `~/fire` call gets no reply and its LaunchCommand is not taken,
/// while the frames still flow; the local console (iceoryx2) still fires.
#[test]
fn with_no_ros_commands_a_ros_peer_cannot_fire_but_the_console_can() {
    assert_loopback_only_namespace();
    let test = "ros_no_commands";
    let domain = ros_domain(test).to_string();
    let prefix = iox_prefix(test);
    let dir = temp_dir(test);
    let mut ros = cyclone_peer("ros_peer.py", &domain);
    ros.args([
        "listen",
        dir.to_str().expect("utf8"),
        "5",
        "--fire-after",
        "0.5",
        "--command-after",
        "0.8",
    ]);
    let mut ros = spawn(ros);
    std::thread::sleep(std::time::Duration::from_millis(800));
    let mut drv = launchsim();
    drv.args([
        "run",
        "--no-rt",
        "--max-late",
        "10000",
        "--no-record",
        "--no-ros-commands",
        "--duration",
        "4s",
    ])
    .env("LAUNCHSIM_IOX_PREFIX", &prefix)
    .env("ROS_DOMAIN_ID", &domain);
    let mut drv = spawn(drv);
    wait_for_driver(&prefix);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let o = launchsim()
        .args(["fire"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("fire");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "driver: {dout}{derr}");
    let (ok, rout, rerr) = output(ros.take());
    assert!(ok, "ros peer: {rout}{rerr}");
    assert!(
        rout.contains("first imu seen, fired True, replied False"),
        "{rout}"
    );
    assert!(read(&dir.join("fire_reply.jsonl")).is_empty());
    assert!(
        dout.contains("0 service calls (0 succeeded), 0 topic commands"),
        "{dout}"
    );
    assert!(dout.contains("launches 1"), "only the console's: {dout}");
}

/// A Cyclone DDS peer floods `~/command` with invalid commands: every one
/// that reaches launchsim is counted (taken by the ROS thread, not taken by
/// the control thread, received and rejected at intake, most by the ROS
/// topic's own rate limit), the run goes on to its end, and the operator's console
/// (iceoryx2, a bucket of its own) still fires during the flood.
#[test]
fn a_flood_on_the_ros_command_topic_is_counted_and_does_not_lock_out_the_console() {
    assert_loopback_only_namespace();
    let test = "ros_flood";
    let domain = ros_domain(test).to_string();
    let prefix = iox_prefix(test);
    let mut drv = launchsim();
    drv.args([
        "run",
        "--no-rt",
        "--max-late",
        "10000",
        "--no-record",
        "--duration",
        "7s",
    ])
    .env("LAUNCHSIM_IOX_PREFIX", &prefix)
    .env("ROS_DOMAIN_ID", &domain);
    let mut drv = spawn(drv);
    wait_for_driver(&prefix);
    let mut flood = cyclone_peer("ros_peer.py", &domain);
    flood.args(["flood", "3"]);
    let mut flood = spawn(flood);
    std::thread::sleep(std::time::Duration::from_millis(2500));
    let o = launchsim()
        .args(["fire", "--timeout", "2s"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("fire");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, fout, ferr) = output(flood.take());
    assert!(ok, "{fout}{ferr}");
    let sent: u64 = fout
        .split("flood: ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next()?.parse().ok())
        .expect("flood count");
    let (ok, dout, derr) = output(drv.take());
    assert!(ok, "{dout}{derr}");
    let after = |key: &str| -> u64 {
        dout.split(key)
            .nth(1)
            .and_then(|t| {
                t.trim_start_matches(['(', ' '])
                    .split_whitespace()
                    .next()?
                    .parse()
                    .ok()
            })
            .unwrap_or_else(|| panic!("{key} in {dout}"))
    };
    let topic = after("service calls (0 succeeded), ");
    let not_taken = after("write failures, ");
    let received = after("commands: ");
    let rejected = after("received, ");
    let limited = after("rejected at intake (");
    assert!(sent > 200, "{fout}");
    // DDS itself may drop part of a flood: the command reader keeps the last
    // 100 samples, and the writer outruns it. What reaches launchsim is all
    // accounted for.
    assert!(topic > 200 && topic <= sent, "{dout}");
    assert_eq!(received, topic - not_taken + 1, "{dout}");
    assert_eq!(
        rejected,
        received - 1,
        "the console's fire alone passed: {dout}"
    );
    assert!(limited > 0, "{dout}");
    assert!(dout.contains("launches 1"), "{dout}");
    assert!(
        dout.contains("ticks 7000") || dout.contains(" dropped "),
        "{dout}"
    );
}

/// Two drivers with the same ROS 2 node name on one domain: both run, and
/// each warns that another node of its name is there (as rcl does).
#[test]
fn two_drivers_with_one_ros_node_name_are_warned() {
    assert_loopback_only_namespace();
    let test = "ros_same_name";
    let domain = ros_domain(test).to_string();
    let start = |k: u32, duration: &str| {
        let mut d = launchsim();
        d.args([
            "run",
            "--no-rt",
            "--max-late",
            "10000",
            "--no-record",
            "--duration",
            duration,
        ])
        .env("LAUNCHSIM_IOX_PREFIX", iox_prefix(&format!("{test}{k}")))
        .env("ROS_DOMAIN_ID", &domain);
        spawn(d)
    };
    let mut first = start(1, "6s");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let mut second = start(2, "4s");
    let (ok2, out2, err2) = output(second.take());
    let (ok1, out1, err1) = output(first.take());
    assert!(ok1 && ok2, "{out1}{err1}{out2}{err2}");
    for (out, err) in [(&out1, &err1), (&out2, &err2)] {
        assert!(
            err.contains("another ROS 2 node named /launchsim is on this domain"),
            "{err}"
        );
        assert!(
            out.contains("WARNING: 1 other participant(s) declared a node of this node's name"),
            "{out}"
        );
    }
}
