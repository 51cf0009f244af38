//! A flood of 100 000 malformed and out-of-range commands per second from
//! one console: every one is rejected and counted, the events about them are
//! bounded (rate limit per sender, one summary per second), an operator on
//! another console still fires during the flood, and the run completes with
//! every tick. (The flood's effect on wake-up latency is a benchmark:
//! bench/bridges.sh, BENCHMARKS.md.)

mod common;

use common::*;

fn number_after(text: &str, key: &str) -> u64 {
    let i = text.find(key).unwrap_or_else(|| panic!("{key} in {text}")) + key.len();
    text[i..]
        .trim_start()
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("number after {key} in {text}"))
}

/// A 7-s driver on `prefix` (no ROS 2, no real-time measures, up to 10 000
/// late ticks before it drops), started and serving.
fn start_driver(prefix: &str, extra: &[&str]) -> Guard {
    let mut drv = launchsim();
    drv.args([
        "run",
        "--no-ros",
        "--no-rt",
        "--max-late",
        "10000",
        "--duration",
        "7s",
    ])
    .args(extra)
    .env("LAUNCHSIM_IOX_PREFIX", prefix);
    let drv = spawn(drv);
    wait_for_driver(prefix);
    drv
}

/// The two floods take turns: two drivers and two floods of 100 000 commands
/// a second at once starve each other's control threads on a 2-core machine,
/// which measures the machine, not the intake.
static ONE_FLOOD_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// `launchsim bench flood` at 100 000 commands/s for 3 s on `prefix`.
fn flood_client(prefix: &str, extra: &[&str]) -> std::process::Command {
    let mut flood = launchsim();
    flood
        .args(["bench", "flood", "--rate", "100000", "--duration", "3s"])
        .args(extra)
        .env("LAUNCHSIM_IOX_PREFIX", prefix);
    flood
}

#[test]
fn a_command_flood_is_rejected_counted_and_does_not_lock_out_the_operator() {
    let _turn = ONE_FLOOD_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let prefix = iox_prefix("flood");
    let mut drv = start_driver(&prefix, &[]);
    let mut flood = spawn(flood_client(&prefix, &[]));
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let o = launchsim()
        .args(["fire", "--timeout", "2s"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix)
        .output()
        .expect("fire");
    assert_eq!(
        o.status.code(),
        Some(0),
        "the operator's fire during the flood: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (ok, fout, ferr) = output(flood.take());
    assert!(ok, "{fout}{ferr}");
    let sent = number_after(&fout, "sent=");
    assert!(sent >= 200_000, "{fout}");
    let (ok, out, err) = output(drv.take());
    assert!(ok, "driver: {out}{err}");
    let received = number_after(&out, "commands:");
    let rejected = number_after(&out, "received,");
    let limited = number_after(&out, "intake (");
    let events = number_after(&out, "rate limit); ");
    // Nearly everything the flood sent arrived (iceoryx2 buffer 4096, drained
    // every millisecond; a control thread kept off the CPU for more than 40 ms
    // by a busy machine loses the oldest to safe overflow, 11 % in one run
    // under a full test command) and all of it but the operator's fire was
    // rejected.
    assert!(received >= sent * 3 / 4, "sent {sent}: {out}");
    assert_eq!(rejected, received - 1, "{out}");
    assert!(limited >= received * 9 / 10, "{out}");
    // Events: at most ~1000/s from the bucket plus summaries, not one per command.
    assert!(events < 6_000, "{events} events: {out}");
    assert!(out.contains("ticks 7000"), "{out}");
    assert!(out.contains("launches 1"), "{out}");
}

/// Well-formed commands pass the intake at its rate limit (1000/s) and each
/// becomes an event: the run's summary keeps the first and the last 1000
/// event lines and counts the rest, so that a driver flooded all day does
/// not grow without bound (driver::collector::Notes).
#[test]
fn a_flood_of_well_formed_commands_leaves_a_bounded_summary() {
    let _turn = ONE_FLOOD_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let prefix = iox_prefix("flood_valid");
    let mut drv = start_driver(&prefix, &["--no-record", "--no-foxglove"]);
    let flood = flood_client(&prefix, &["--valid"]);
    let (ok, fout, ferr) = output(spawn(flood).take());
    assert!(ok, "{fout}{ferr}");
    let (ok, out, err) = output(drv.take());
    assert!(ok, "driver: {out}{err}");
    let events: Vec<&str> = out
        .lines()
        .skip_while(|l| *l != "events:")
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .collect();
    let applied = events
        .iter()
        .filter(|l| l.contains(" engage (tick "))
        .count();
    let omitted = events
        .iter()
        .find_map(|l| l.strip_prefix("  … "))
        .and_then(|l| l.split(' ').next())
        .and_then(|n| n.parse::<usize>().ok())
        .unwrap_or_else(|| panic!("no line of omitted events: {out}"));
    // More than the 2000 kept lines arrived (a second of the rate limit at least).
    assert!(omitted >= 1, "{out}");
    assert_eq!(
        events.len(),
        2001,
        "the first 1000, the omitted count, the last 1000"
    );
    // Nearly all of them the engages (a dropped tick would be a line too).
    assert!(applied >= 1900, "{applied} engages listed: {out}");
}
