//! Bench commands of the bridges (bench/bridges.sh runs them side by side):
//! - `bench flood`: sends malformed and out-of-range commands over iceoryx2
//!   at a given rate, to a running driver;
//! - `bench iox-latency`: another process's view of the motion stream:
//!   receive time minus the frame's tick stamp, woken by the event service;
//! - `bench iox-bare-pub`: the bare iceoryx2 pair's publisher: a 1 kHz
//!   clock_nanosleep loop sending a MotionFrame-sized sample stamped at wake-up;
//! - `bench ros-bare-pub`: the bare ros2-client publisher of `sensor_msgs/Imu`
//!   on the driver's topic, paced the same way.

use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::Args;

use bridges::iox::{self, Client, MotionSubscriber};
use bridges::wire::{CommandRecord, command_flags, command_kind, timing};
use rt_core::frame::MotionFrame;
use rt_core::pacing::{monotonic_ns, realtime_ns, sleep_until_ns, wait_until_ns};
use rt_core::stats::Histogram;
use rt_core::time::parse_duration_ns;

use driver::RtArgs;

/// `launchsim bench flood`.
#[derive(Args, Clone, Debug)]
pub struct FloodArgs {
    /// Commands per second.
    #[arg(long, default_value_t = 100_000)]
    pub rate: u64,
    /// How long.
    #[arg(long, default_value = "3s")]
    pub duration: String,
    /// Send well-formed engages at once instead: the intake passes them
    /// (its rate limit aside) and the executive applies each (an engaged
    /// platform stays engaged), an event and a summary line per command.
    #[arg(long)]
    pub valid: bool,
}

/// `launchsim bench iox-latency`.
#[derive(Args, Clone, Debug)]
pub struct LatencyArgs {
    /// How long to measure.
    #[arg(long, default_value = "20s")]
    pub duration: String,
}

/// `launchsim bench iox-bare-pub` and `ros-bare-pub`.
#[derive(Args, Clone, Debug)]
pub struct BarePubArgs {
    /// How long to publish.
    #[arg(long, default_value = "20s")]
    pub duration: String,
    /// Rate.
    #[arg(long, default_value_t = 1000)]
    pub rate_hz: u64,
    /// Real-time options of the loop thread.
    #[command(flatten)]
    pub rt: RtArgs,
}

/// The n-th command of a flood: a rotation of everything the intake must refuse.
pub fn bad_command(sender: u64, n: u64) -> CommandRecord {
    let mut r = CommandRecord::new(command_kind::FIRE, sender, n, timing::NOW, 0);
    match n % 6 {
        0 => r.version = 99,
        1 => {
            r.timing = timing::AT;
            r.time_ns = -1_000_000;
        }
        2 => {
            r.flags = command_flags::HAS_ELEVATION;
            r.elevation_rad = f64::NAN;
        }
        3 => {
            r.kind = command_kind::PROGRAM;
            r.set_program_name("no-such-program");
        }
        4 => {
            r.timing = timing::AT;
            r.time_ns = 0; // tick 0 is in the past once the run is going
        }
        _ => r.kind = 77,
    }
    r
}

/// `launchsim bench flood`.
pub fn flood(a: FloodArgs) -> Result<()> {
    let ns = parse_duration_ns(&a.duration).context("--duration")?;
    if a.rate == 0 {
        bail!("--rate must be positive");
    }
    let node = iox::node(&format!("launchsim-flood-{}", std::process::id()))?;
    let client = Client::open(&node)?;
    let sender = 0x000F_100D_0000_0000 | std::process::id() as u64;
    let batch = (a.rate / 1000).max(1);
    let period = 1_000_000_000 * batch / a.rate;
    let t0 = monotonic_ns();
    let mut sent = 0u64;
    let mut failed = 0u64;
    let mut next = t0;
    while monotonic_ns() - t0 < ns {
        for _ in 0..batch {
            let c = if a.valid {
                CommandRecord::new(command_kind::ENGAGE, sender, sent, timing::NOW, 0)
            } else {
                bad_command(sender, sent)
            };
            match client.send_quiet(&c) {
                Ok(_) => sent += 1,
                Err(_) => failed += 1,
            }
        }
        client.notify();
        next += period;
        sleep_until_ns(next);
    }
    let secs = (monotonic_ns() - t0) as f64 / 1e9;
    out!(
        "RESULT flood sent={sent} failed={failed} seconds={secs:.2} rate={:.0}",
        sent as f64 / secs
    );
    Ok(())
}

fn print_latency(what: &str, h: &Histogram, gaps: u64) {
    out!(
        "RESULT {what}_latency_us p50={:.1} p99={:.1} p99.9={:.1} max={:.1} n={} gaps={gaps}",
        h.quantile(0.5) as f64 / 1e3,
        h.quantile(0.99) as f64 / 1e3,
        h.quantile(0.999) as f64 / 1e3,
        h.max() as f64 / 1e3,
        h.count()
    );
}

/// `launchsim bench iox-latency`.
pub fn iox_latency(a: LatencyArgs) -> Result<()> {
    let ns = parse_duration_ns(&a.duration).context("--duration")?;
    let node = iox::node(&format!("launchsim-latency-{}", std::process::id()))?;
    // Wait up to 10 s for a publisher to create the service.
    let t_open = monotonic_ns();
    let sub = loop {
        match MotionSubscriber::open(&node) {
            Ok(s) => break s,
            Err(e) if monotonic_ns() - t_open > 10_000_000_000 => return Err(e.into()),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    };
    // Skip the history the service replays on connection.
    sub.drain(&mut |_| {})?;
    let mut h = Histogram::new();
    let mut last: Option<u64> = None;
    let mut gaps = 0;
    let t0 = monotonic_ns();
    while monotonic_ns() - t0 < ns {
        sub.wait_and_drain(Duration::from_millis(100), |f: &MotionFrame| {
            let now = realtime_ns();
            h.record((now - f.wall_time_ns).max(0) as u64);
            if let Some(l) = last
                && f.tick != l + 1
            {
                gaps += 1;
            }
            last = Some(f.tick);
        })?;
    }
    print_latency("iox", &h, gaps);
    Ok(())
}

fn pace(a: &BarePubArgs, mut each: impl FnMut(u64, i64)) -> Result<()> {
    if a.rate_hz == 0 || 1_000_000_000 % a.rate_hz != 0 {
        bail!("--rate-hz must divide 1 s into whole ns");
    }
    let ns = parse_duration_ns(&a.duration).context("--duration")?;
    let period = 1_000_000_000 / a.rate_hz;
    let rt = a.rt.config(period)?;
    let report = rt_core::rt_setup::apply(&rt);
    if let Some(w) = report.warning() {
        eprintln!("launchsim: {w}");
    }
    let t0 = monotonic_ns() + 2 * period;
    let ticks = ns / period;
    for k in 0..ticks {
        wait_until_ns(monotonic_ns(), t0 + k * period, rt.spin_ns);
        each(k, realtime_ns());
    }
    Ok(())
}

/// `launchsim bench iox-bare-pub`.
pub fn iox_bare_pub(a: BarePubArgs) -> Result<()> {
    let node = iox::node("launchsim-bare-pub")?;
    let mut p = iox::MotionPublisher::create(&node, 1_000_000_000 / a.rate_hz.max(1))?;
    let mut f = MotionFrame::default();
    let mut sent = 0u64;
    pace(&a, |k, wall| {
        f.tick = k;
        f.wall_time_ns = wall;
        rt_core::FrameSink::publish(&mut p, &f);
        sent += 1;
    })?;
    out!("RESULT bare_pub sent={sent} failures={}", p.send_failures);
    Ok(())
}

/// `launchsim bench ros-bare-pub`.
pub fn ros_bare_pub(a: BarePubArgs) -> Result<()> {
    let b = bridges::ros::BarePublisher::new(
        bridges::ros::domain_id_from_env()?,
        bridges::ros::localhost_only_from_env(),
    )?;
    let mut failures = 0u64;
    let body = rt_core::frame::BodyKinematics::at_rest();
    pace(&a, |_, wall| {
        if !b.publish(&body, wall) {
            failures += 1;
        }
    })?;
    out!("RESULT ros_bare_pub failures={failures}");
    Ok(())
}
