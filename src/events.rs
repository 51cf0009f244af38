//! `launchsim events`: the running driver's event stream (iceoryx2), its
//! sequence numbers checked.

use std::time::{Duration, Instant};

use anyhow::Result;
use clap::Args;

use bridges::iox::{self, Client};
use bridges::wire::event_kind;

use crate::client::{duration, no_driver, open_within};

/// `launchsim events`.
#[derive(Args, Clone, Debug)]
pub struct EventsArgs {
    /// Stop after this many events.
    #[arg(long)]
    pub count: Option<u64>,
    /// Stop when no event arrives for this long (default: until Ctrl-C or the driver stops).
    #[arg(long)]
    pub idle: Option<String>,
    /// How long to wait for a driver to appear.
    #[arg(long, default_value = "2s", allow_hyphen_values = true)]
    pub timeout: String,
}

/// `launchsim events`: prints the driver's event stream and checks its
/// sequence numbers.
pub fn run(a: EventsArgs) -> Result<()> {
    let timeout = duration(&a.timeout, "--timeout")?;
    let idle = match &a.idle {
        Some(s) => Some(duration(s, "--idle")?),
        None => None,
    };
    let node = iox::node(&format!("launchsim-events-{}", std::process::id()))
        .map_err(|e| no_driver(e.to_string()))?;
    let client = open_within(timeout, || Client::open(&node))?;
    driver::signal::install_stop_signal();
    let (mut n, mut gaps, mut last_seq) = (0u64, 0u64, None::<u64>);
    let mut last_event = Instant::now();
    let mut stopped = false;
    while !stopped && !driver::signal::stopped() {
        let evs = client
            .wait_events(Duration::from_millis(100))
            .map_err(|e| no_driver(e.to_string()))?;
        if !evs.is_empty() {
            last_event = Instant::now();
        }
        for e in evs {
            if let Some(l) = last_seq
                && e.seq != l + 1
            {
                // A driver restart starts again at 1.
                if e.seq != 1 {
                    gaps += 1;
                }
            }
            last_seq = Some(e.seq);
            n += 1;
            out!(
                "#{} {:>10} tick {} {} {}",
                e.seq,
                e.kind_name(),
                e.tick,
                e.subject(),
                e.text()
            );
            if e.kind == event_kind::STATE && e.reason == bridges::wire::state::STOPPING {
                stopped = true;
            }
            if a.count.is_some_and(|c| n >= c) {
                stopped = true;
                break;
            }
        }
        if idle.is_some_and(|d| last_event.elapsed() >= d) {
            break;
        }
    }
    eprintln!("events: {n} received, {gaps} gap(s) in sequence numbers");
    Ok(())
}
