//! No loss at 1 kHz for 60 s: an iceoryx2 subscriber in another process
//! (`launchsim echo`) receives every tick in order, and the event stream
//! (`launchsim events`) has no gap in its sequence numbers while commands,
//! accepted and rejected, come in every few seconds.

mod common;

use std::time::Duration;

use common::*;

fn number_after(text: &str, key: &str) -> u64 {
    let i = text
        .find(key)
        .unwrap_or_else(|| panic!("{key:?} in {text}"))
        + key.len();
    text[i..]
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("number after {key:?} in {text}"))
}

#[test]
fn sixty_seconds_at_1_khz_lose_no_frame_and_no_event() {
    let prefix = iox_prefix("noloss");
    let mut echo = launchsim();
    echo.args(["echo", "--every", "1000000000", "--timeout", "5s"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut echo = spawn(echo);
    let mut events = launchsim();
    events
        .args(["events", "--timeout", "10s"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut events = spawn(events);
    std::thread::sleep(Duration::from_millis(200));
    let mut drv = launchsim();
    drv.args(["run", "--no-ros", "--duration", "60s", "--fire-at", "1s"])
        .env("LAUNCHSIM_IOX_PREFIX", &prefix);
    let mut drv = spawn(drv);
    wait_for_driver(&prefix);
    let mut sent = 0;
    for k in 0..11 {
        std::thread::sleep(Duration::from_secs(5));
        let args: &[&str] = if k % 2 == 0 {
            &["fire"]
        } else {
            &["fire", "--at", "0s"]
        };
        let o = launchsim()
            .args(args)
            .env("LAUNCHSIM_IOX_PREFIX", &prefix)
            .output()
            .expect("client");
        assert_eq!(o.status.code(), Some(if k % 2 == 0 { 0 } else { 1 }), "{k}");
        sent += 1;
    }
    let (ok, out, err) = output(drv.take());
    assert!(ok, "driver: {out}{err}");
    // The loop itself may drop ticks when this VM stalls it (counted, and
    // each range announced as an event); the subscriber must then see
    // exactly the ticks that ran: one gap per dropped range, nothing else.
    let ticks = number_after(&out, "  ticks ");
    let drop_ranges = out
        .lines()
        .filter(|l| l.contains(" dropped ") && l.contains("tick(s) from tick"))
        .count();
    let dropped = number_after(&out, "  dropped ");
    assert_eq!(ticks + dropped, 60_000, "{out}");
    let (ok, _, eerr) = output(echo.take());
    assert!(ok, "{eerr}");
    assert!(
        eerr.contains(&format!(
            "{ticks} frames, {drop_ranges} gap(s) in tick order, ticks 0 to 59999"
        )),
        "{eerr} / driver: {out}"
    );
    let (ok, eout, everr) = output(events.take());
    assert!(ok, "{everr}");
    assert!(everr.contains("0 gap(s)"), "{everr}");
    // running, --fire-at accepted + applied, per CLI fire accepted + applied
    // or one rejection, stopping.
    let n = eout.lines().count();
    assert_eq!(
        n,
        1 + 2 + 6 * 2 + 5 + drop_ranges + 1,
        "{sent} commands: {eout}"
    );
    assert!(
        eout.lines().next().is_some_and(|l| l.starts_with("#1 ")),
        "{eout}"
    );
}
