//! `launchsim echo`: live motion frames from the running driver (iceoryx2).

use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use clap::Args;

use bridges::iox::{self, MotionSubscriber};
use rt_core::frame::flags;
use rt_core::time::format_ns_as_s;

use crate::client::{duration, no_driver, open_within};

/// `launchsim echo`.
#[derive(Args, Clone, Debug)]
pub struct EchoArgs {
    /// Stop after this many frames (default: until the driver stops or Ctrl-C).
    #[arg(long)]
    pub count: Option<u64>,
    /// Print every n-th frame.
    #[arg(long, default_value_t = 100)]
    pub every: u64,
    /// Give up when no frame arrives for this long.
    #[arg(long, default_value = "2s", allow_hyphen_values = true)]
    pub timeout: String,
}

/// `launchsim echo`.
pub fn run(a: EchoArgs) -> Result<()> {
    if a.every == 0 {
        bail!("--every must be at least 1");
    }
    let timeout = duration(&a.timeout, "--timeout")?;
    let node = iox::node(&format!("launchsim-echo-{}", std::process::id()))
        .map_err(|e| no_driver(e.to_string()))?;
    let sub = open_within(timeout, || MotionSubscriber::open(&node))?;
    driver::signal::install_stop_signal();
    out!(
        "{:>9} {:>10} {:>5} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "tick",
        "t[s]",
        "flags",
        "z[m]",
        "pitch",
        "az[m/s2]",
        "phi2",
        "shots"
    );
    let mut seen = 0u64;
    let mut first: Option<u64> = None;
    let mut last: Option<u64> = None;
    let mut gaps = 0u64;
    // Ticks missing from the sequence, and those of them that the loop did
    // not drop (the frame after a drop carries AFTER_DROP): lost on the way.
    let (mut missing, mut unexplained) = (0u64, 0u64);
    let mut idle_since = Instant::now();
    while !driver::signal::stopped() {
        let n = sub
            .wait_and_drain(Duration::from_millis(100), |f| {
                if a.count.is_some_and(|c| seen >= c) {
                    return;
                }
                if let Some(l) = last
                    && f.tick != l + 1
                {
                    gaps += 1;
                    let n = f.tick.saturating_sub(l + 1);
                    missing += n;
                    if f.flags & flags::AFTER_DROP == 0 {
                        unexplained += n.max(1);
                    }
                }
                last = Some(f.tick);
                first.get_or_insert(f.tick);
                if f.tick % a.every == 0 {
                    let fl = format!(
                        "{}{}{}",
                        if f.flags & flags::LAUNCH_ACTIVE != 0 {
                            "L"
                        } else {
                            "-"
                        },
                        if f.flags & flags::FAULT != 0 {
                            "F"
                        } else {
                            "-"
                        },
                        if f.flags & (flags::LATE | flags::AFTER_DROP) != 0 {
                            "T"
                        } else {
                            "-"
                        },
                    );
                    out!(
                        "{:>9} {:>10.3} {:>5} {:>10.5} {:>10.5} {:>10.3} {:>10.5} {:>10}",
                        f.tick,
                        f.sim_time_ns as f64 / 1e9,
                        fl,
                        f.truck.position_m[2],
                        f.truck.pitch_rad(),
                        f.truck.acceleration_m_per_s2[2],
                        f.launcher.pitch_rad(),
                        f.shot_index
                    );
                }
                seen += 1;
            })
            .map_err(|e| no_driver(e.to_string()))?;
        if n > 0 {
            idle_since = Instant::now();
        } else if idle_since.elapsed() >= timeout {
            if seen == 0 {
                return Err(no_driver(format!(
                    "no frame within {} (is a launchsim driver running?)",
                    format_ns_as_s(timeout.as_nanos() as u64)
                )));
            }
            break;
        }
        if a.count.is_some_and(|c| seen >= c) {
            break;
        }
    }
    eprintln!(
        "echo: {seen} frames, {gaps} gap(s) in tick order, ticks {} to {}; {missing} ticks missing, {unexplained} not dropped by the loop",
        first.map_or("-".into(), |t| t.to_string()),
        last.map_or("-".into(), |t| t.to_string())
    );
    Ok(())
}
