//! The live Foxglove view (issue 17, part 1), with a real WebSocket client
//! speaking the server's own subprotocol (`foxglove.sdk.v1`,
//! tests/peers/foxglove_client.py on Python `websockets`): during a paced run
//! it gets the server info and the channels with their schemas, subscribes,
//! and the motion samples it decodes equal the run's recording bit for bit,
//! at the decimated rate; the launch reaches its event log. Nothing binds
//! beyond 127.0.0.1.

mod common;

use std::io::{BufRead, BufReader};
use std::sync::mpsc;
use std::time::Duration;

use common::*;

fn json_pairs(text: &str, key: &str) -> Vec<Vec<u64>> {
    let start = text.find(&format!("\"{key}\": [")).expect(key);
    let body = &text[start..];
    let end = body.find("\n ]").expect("end of list");
    body[..end]
        .split('[')
        .skip(2)
        .map(|row| {
            row.split([',', ']'])
                .filter_map(|x| x.trim().parse::<u64>().ok())
                .collect()
        })
        .collect()
}

/// Reads `stream` line by line on a thread: the first `ws://…` address
/// comes out of the receiver, all the text out of the handle.
fn watch_for_url(
    stream: impl std::io::Read + Send + 'static,
) -> (mpsc::Receiver<String>, std::thread::JoinHandle<String>) {
    let (tx, rx) = mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut all = String::new();
        for line in BufReader::new(stream).lines().map_while(Result::ok) {
            if let Some(i) = line.find("ws://") {
                let _ = tx.send(
                    line[i..]
                        .split_whitespace()
                        .next()
                        .unwrap_or("")
                        .to_string(),
                );
            }
            all.push_str(&line);
            all.push('\n');
        }
        all
    });
    (rx, reader)
}

/// Runs the Foxglove client against `url` for `seconds`; its JSON.
fn client(url: &str, seconds: &str, out_json: &std::path::Path) {
    let o = python()
        .arg(peer("foxglove_client.py"))
        .arg(url)
        .arg(seconds)
        .arg(out_json)
        .output()
        .expect("python");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A paced run with the view on a free port, recording to `rec_dir`; the
/// child, the view's address and the reader of its stdout.
fn view_run(
    test: &str,
    rec_dir: &std::path::Path,
    args: &[&str],
) -> (std::process::Child, String, std::thread::JoinHandle<String>) {
    let mut c = launchsim();
    c.args(["run", "--no-ros", "--no-rt", "--engage-at", "0s"])
        .args(["--foxglove-port", "0"])
        .args(args)
        .arg("--record-dir")
        .arg(rec_dir)
        .env("LAUNCHSIM_IOX_PREFIX", iox_prefix(test));
    let mut child = spawn(c).take();
    let (rx, reader) = watch_for_url(child.stdout.take().expect("stdout"));
    let url = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("the driver names its Foxglove address");
    (child, url, reader)
}

#[test]
fn a_foxglove_client_sees_the_run_live_equal_to_its_recording() {
    let dir = temp_dir("foxglove");
    let rec_dir = dir.join("rec");
    let (mut child, url, reader) = view_run(
        "foxglove",
        &rec_dir,
        &[
            "--duration",
            "9s",
            "--fire-at",
            "5s",
            "--foxglove-rate",
            "50",
        ],
    );
    assert!(url.starts_with("ws://127.0.0.1:"), "{url}");
    let out_json = dir.join("foxglove.json");
    client(&url, "5", &out_json);
    let status = child.wait().expect("driver");
    let out = reader.join().expect("stdout");
    assert!(status.success(), "{out}");
    let s = read(&out_json);

    assert!(s.contains("\"subprotocol\": \"foxglove.sdk.v1\""), "{s}");
    assert!(s.contains("\"name\": \"launchsim "), "{s}");
    for (topic, encoding, schema) in [
        ("/tf", "protobuf", "foxglove.FrameTransforms"),
        (
            "/launchsim/platform/scene",
            "protobuf",
            "foxglove.SceneUpdate",
        ),
        ("/launchsim/motion", "json", "launchsim.Motion"),
        ("/launchsim/events", "protobuf", "foxglove.Log"),
        ("/launchsim/impacts", "protobuf", "foxglove.SceneUpdate"),
    ] {
        let want = format!(
            "\"{topic}\": {{\n   \"encoding\": \"{encoding}\",\n   \"schemaName\": \"{schema}\""
        );
        assert!(s.contains(&want), "{topic}: {s}");
    }
    assert!(
        !s.contains("\"schema\": false"),
        "every channel has its schema: {s}"
    );
    assert!(
        s.contains("launch at 5s (tick 5000)"),
        "the launch in the event log: {s}"
    );

    // Every sample equals the recorded frame of its tick, bit for bit, and
    // is logged at the frame's stamp; 50 Hz of a 1 kHz loop: every 20th tick.
    let rec = recordings::reader::read_file(&one_file(&rec_dir)).expect("recording");
    let by_tick: std::collections::BTreeMap<u64, &rt_core::MotionFrame> =
        rec.frames.iter().map(|f| (f.tick, f)).collect();
    let samples = json_pairs(&s, "samples");
    assert!(samples.len() > 100, "{} samples: {s}", samples.len());
    for row in &samples {
        let [tick, bits, log_time] = row[..] else {
            panic!("{row:?}")
        };
        assert_eq!(tick % 20, 0, "{row:?}");
        let f = by_tick
            .get(&tick)
            .unwrap_or_else(|| panic!("tick {tick} not recorded"));
        assert_eq!(
            bits,
            f.truck.acceleration_m_per_s2[2].to_bits(),
            "tick {tick}"
        );
        assert_eq!(log_time, f.wall_time_ns as u64, "tick {tick}");
    }
    assert!(
        samples.iter().any(|r| r[1] != 0.0f64.to_bits()),
        "the launch moves the truck in the samples"
    );
    assert!(
        out.contains("foxglove: ") && out.contains("at most 1 client(s)"),
        "{out}"
    );
}

#[test]
fn a_taken_port_leaves_the_run_without_a_view_and_says_why() {
    let held = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    let port = held.local_addr().expect("addr").port().to_string();
    let o = launchsim()
        .args([
            "run",
            "--duration",
            "1s",
            "--no-ros",
            "--no-rt",
            "--no-record",
            "--no-iceoryx",
        ])
        .args(["--foxglove-port", &port])
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("no live view: the Foxglove WebSocket server on 127.0.0.1:")
            && err.contains("--no-foxglove"),
        "{err}"
    );
    let o = launchsim()
        .args([
            "run",
            "--duration",
            "1s",
            "--no-record",
            "--foxglove-rate",
            "5000",
        ])
        .output()
        .expect("run");
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("--foxglove-rate 5000: must lie in (0, 1000] Hz"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_replay_serves_the_recorded_frames_to_foxglove() {
    let dir = temp_dir("foxglove_replay");
    let rec_dir = dir.join("rec");
    let file = record_quietly(
        &rec_dir,
        &[
            "--duration",
            "6s",
            "--engage-at",
            "0s",
            "--fire-at",
            "2s",
            "--no-foxglove",
        ],
    );
    let mut c = launchsim();
    c.args(["replay", "--no-ros", "--no-iceoryx", "--foxglove-port", "0"])
        .arg(&file);
    let mut guard = spawn(c);
    let mut child = guard.take();
    let (rx, reader) = watch_for_url(child.stderr.take().expect("stderr"));
    let url = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("the replay names its Foxglove address");
    let out_json = dir.join("foxglove.json");
    client(&url, "3", &out_json);
    let out = child.wait_with_output().expect("replay");
    let err = reader.join().expect("stderr");
    assert!(out.status.success(), "{err}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("foxglove: "), "{stdout}");
    let s = read(&out_json);
    assert!(
        s.contains("\"/launchsim/platform/scene\""),
        "the recorded platform: {s}"
    );
    let rec = recordings::reader::read_file(&file).expect("recording");
    let by_tick: std::collections::BTreeMap<u64, &rt_core::MotionFrame> =
        rec.frames.iter().map(|f| (f.tick, f)).collect();
    let samples = json_pairs(&s, "samples");
    assert!(samples.len() > 100, "{} samples: {s}", samples.len());
    for row in &samples {
        let f = by_tick[&row[0]];
        assert_eq!(
            row[1],
            f.truck.acceleration_m_per_s2[2].to_bits(),
            "tick {}",
            row[0]
        );
        assert_eq!(
            row[2], f.wall_time_ns as u64,
            "the recorded stamp, tick {}",
            row[0]
        );
    }
}

/// Starts a misbehaving client (tests/peers/foxglove_bad.py `mode`).
fn bad_client(mode: &str, url: &str, seconds: &str) -> Guard {
    let mut c = python();
    c.arg(peer("foxglove_bad.py")).args([mode, url, seconds]);
    spawn(c)
}

#[test]
fn a_client_that_never_reads_and_one_that_floods_leave_the_run_whole() {
    let dir = temp_dir("foxglove_bad");
    let rec_dir = dir.join("rec");
    let (mut child, url, reader) = view_run(
        "foxglove_bad",
        &rec_dir,
        &[
            "--duration",
            "12s",
            "--max-late",
            "100000",
            "--fire-at",
            "6s",
        ],
    );
    let mut stall = bad_client("stall", &url, "8");
    let mut flood = bad_client("flood", &url, "6");
    // A well-behaved client beside them still gets the live view.
    let out_json = dir.join("good.json");
    std::thread::sleep(Duration::from_secs(2));
    client(&url, "3", &out_json);
    let (_, flooded, ferr) = output(flood.take());
    let (_, stalled, serr) = output(stall.take());
    let status = child.wait().expect("driver");
    let out = reader.join().expect("stdout");
    assert!(status.success(), "{out}");
    assert!(flooded.starts_with("flood"), "{flooded}{ferr}");
    assert!(stalled.starts_with("stall"), "{stalled}{serr}");
    let good = read(&out_json);
    assert!(
        json_pairs(&good, "samples").len() > 50,
        "the good client's samples: {good}"
    );
    // The loop and the recorder did not notice: every tick recorded, nothing
    // dropped or refused, no heap on the loop.
    assert!(out.contains("recording: "), "{out}");
    assert!(out.contains(" 0 frames not taken"), "{out}");
    assert!(out.contains("loop heap: 0 system allocations"), "{out}");
    let rec = recordings::reader::read_file(&one_file(&rec_dir)).expect("recording");
    assert_eq!(rec.frames.len(), 12_000, "{out}");
    assert!(
        rec.frames.windows(2).all(|w| w[1].tick == w[0].tick + 1),
        "no tick missing from the recording"
    );
}
