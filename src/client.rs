//! `launchsim fire | abort | reset | echo`: clients of a running driver over
//! iceoryx2. A command exits 0 only when the driver acknowledged it:
//! a fire now, an abort or a reset when the loop applied it; a fire at a
//! time or a program when every shot was scheduled. Exit 1 when the driver
//! rejected it (the reason is printed), 3 when no driver runs or none
//! answered in time.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Args;

use bridges::iox::{self, Client, MotionSubscriber};
use bridges::wire::{
    CommandRecord, EventRecord, MAX_PROGRAM_SHOTS, command_flags, command_kind, event_kind, timing,
};
use rt_core::frame::flags;
use rt_core::time::{format_ns_as_s, parse_duration_ns};

/// Exit code when no driver runs or none acknowledged in time.
pub const EXIT_NO_DRIVER: u8 = 3;
/// Exit code when the driver rejected the command.
pub const EXIT_REJECTED: u8 = 1;

/// A client failure with its exit code.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct ClientError {
    /// What happened.
    pub message: String,
    /// Exit code.
    pub code: u8,
}

fn no_driver(message: String) -> anyhow::Error {
    ClientError {
        message,
        code: EXIT_NO_DRIVER,
    }
    .into()
}

/// Options of every command client.
#[derive(Args, Clone, Debug)]
pub struct ClientArgs {
    /// How long to wait for the driver's acknowledgement.
    #[arg(long, default_value = "2s")]
    pub timeout: String,
}

/// `launchsim fire`.
#[derive(Args, Clone, Debug)]
pub struct FireArgs {
    /// Sim time of the launch (default: now).
    #[arg(long, value_name = "TIME", conflicts_with = "after")]
    pub at: Option<String>,
    /// Delay after the driver receives the command.
    #[arg(long, value_name = "DELAY")]
    pub after: Option<String>,
    /// A program: a name from the running profile, or a program TOML file.
    #[arg(long, value_name = "NAME|FILE")]
    pub program: Option<String>,
    /// Launcher elevation the trainee fires at, degrees (checked against the model's).
    #[arg(long, value_name = "DEG")]
    pub elevation: Option<f64>,
    #[command(flatten)]
    pub client: ClientArgs,
}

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
    #[arg(long, default_value = "2s")]
    pub timeout: String,
}

fn sender_id() -> u64 {
    let pid = std::process::id() as u64;
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos() as u64);
    (pid << 32) | (nanos & 0xffff_ffff) | 1
}

fn signed_ns(s: &str, what: &str) -> Result<i64> {
    let ns = parse_duration_ns(s).with_context(|| format!("{what} {s}"))?;
    i64::try_from(ns).with_context(|| format!("{what} {s}: too large"))
}

/// Builds the command record of `launchsim fire`.
pub fn fire_record(a: &FireArgs, sender: u64) -> Result<CommandRecord> {
    let (t, time_ns) = match (&a.at, &a.after) {
        (Some(at), _) => (timing::AT, signed_ns(at, "--at")?),
        (None, Some(after)) => (timing::AFTER, signed_ns(after, "--after")?),
        (None, None) => (timing::NOW, 0),
    };
    let mut r = CommandRecord::new(command_kind::FIRE, sender, 1, t, time_ns);
    if let Some(p) = &a.program {
        r.kind = command_kind::PROGRAM;
        if Path::new(p).is_file() {
            let prog = motion_profiles::program::load(p)?;
            if prog.offsets_ns.len() > MAX_PROGRAM_SHOTS {
                bail!("--program {p}: more than {MAX_PROGRAM_SHOTS} shots");
            }
            r.shot_count = prog.offsets_ns.len() as u32;
            for (dst, &o) in r.shot_offsets_ns.iter_mut().zip(&prog.offsets_ns) {
                *dst = o as i64;
            }
        } else {
            motion_profiles::program::check_name(p).map_err(|why| {
                anyhow::anyhow!("--program {p}: not a file, and as a name it {why}")
            })?;
            r.set_program_name(p);
        }
    }
    if let Some(deg) = a.elevation {
        r.flags |= command_flags::HAS_ELEVATION;
        r.elevation_rad = deg.to_radians();
    }
    Ok(r)
}

/// Sends `rec` and waits for the acknowledgement; prints what happened.
pub fn send_and_wait(rec: &CommandRecord, timeout: &str) -> Result<()> {
    let timeout = Duration::from_nanos(parse_duration_ns(timeout).context("--timeout")?);
    let node = iox::node(&format!("launchsim-client-{}", std::process::id()))
        .map_err(|e| no_driver(e.to_string()))?;
    let client = Client::open(&node).map_err(|e| no_driver(e.to_string()))?;
    let receivers = client.send(rec).map_err(|e| no_driver(e.to_string()))?;
    if receivers == 0 {
        return Err(no_driver(
            "no launchsim driver is listening on launchsim/command".into(),
        ));
    }
    let deadline = Instant::now() + timeout;
    let scheduled_is_enough = rec.timing != timing::NOW || rec.kind == command_kind::PROGRAM;
    let mut accepted = 0u32;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(no_driver(format!(
                "no acknowledgement from the driver within {}",
                format_ns_as_s(timeout.as_nanos() as u64)
            )));
        }
        let events = client
            .wait_events(left.min(Duration::from_millis(100)))
            .map_err(|e| no_driver(e.to_string()))?;
        for e in events
            .iter()
            .filter(|e| e.sender == rec.sender && e.request_id == rec.request_id)
        {
            match e.kind {
                event_kind::REJECTED | event_kind::CANCELLED => {
                    return Err(ClientError {
                        message: format!("{} {}: {}", describe(rec), e.kind_name(), e.text()),
                        code: EXIT_REJECTED,
                    }
                    .into());
                }
                event_kind::ACCEPTED => {
                    accepted += 1;
                    if scheduled_is_enough && accepted >= e.shots.max(1) {
                        out!("{}: {}", describe(rec), scheduled_text(e, accepted));
                        return Ok(());
                    }
                }
                event_kind::APPLIED if !scheduled_is_enough => {
                    out!("{}: {}", describe(rec), e.text());
                    return Ok(());
                }
                _ => {}
            }
        }
    }
}

fn scheduled_text(e: &EventRecord, accepted: u32) -> String {
    if accepted > 1 {
        format!("{accepted} shots scheduled, the last {}", e.text())
    } else {
        e.text()
    }
}

fn describe(rec: &CommandRecord) -> String {
    bridges::wire::command_kind_name(rec.kind).to_string()
}

/// `launchsim fire`.
pub fn fire(a: FireArgs) -> Result<()> {
    let rec = fire_record(&a, sender_id())?;
    send_and_wait(&rec, &a.client.timeout)
}

/// `launchsim abort` / `launchsim reset`.
pub fn simple(kind: u32, a: ClientArgs) -> Result<()> {
    let rec = CommandRecord::new(kind, sender_id(), 1, timing::NOW, 0);
    send_and_wait(&rec, &a.timeout)
}

/// `launchsim echo`.
pub fn echo(a: EchoArgs) -> Result<()> {
    if a.every == 0 {
        bail!("--every must be at least 1");
    }
    let timeout = Duration::from_nanos(parse_duration_ns(&a.timeout).context("--timeout")?);
    let node = iox::node(&format!("launchsim-echo-{}", std::process::id()))
        .map_err(|e| no_driver(e.to_string()))?;
    // A driver may be about to start: retry opening until the timeout.
    let opened = Instant::now();
    let sub = loop {
        match MotionSubscriber::open(&node) {
            Ok(s) => break s,
            Err(e) if opened.elapsed() >= timeout => return Err(no_driver(e.to_string())),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    };
    crate::run::install_stop_signal();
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
    let mut idle_since = Instant::now();
    while !crate::run::stop_flag().load(std::sync::atomic::Ordering::Relaxed) {
        let n = sub
            .wait_and_drain(Duration::from_millis(100), |f| {
                if a.count.is_some_and(|c| seen >= c) {
                    return;
                }
                if let Some(l) = last
                    && f.tick != l + 1
                {
                    gaps += 1;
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
        "echo: {seen} frames, {gaps} gap(s) in tick order, ticks {} to {}",
        first.map_or("-".into(), |t| t.to_string()),
        last.map_or("-".into(), |t| t.to_string())
    );
    Ok(())
}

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
    #[arg(long, default_value = "2s")]
    pub timeout: String,
}

/// `launchsim events`: prints the driver's event stream and checks its
/// sequence numbers.
pub fn events(a: EventsArgs) -> Result<()> {
    let timeout = Duration::from_nanos(parse_duration_ns(&a.timeout).context("--timeout")?);
    let idle = match &a.idle {
        Some(s) => Some(Duration::from_nanos(
            parse_duration_ns(s).context("--idle")?,
        )),
        None => None,
    };
    let node = iox::node(&format!("launchsim-events-{}", std::process::id()))
        .map_err(|e| no_driver(e.to_string()))?;
    let opened = Instant::now();
    let client = loop {
        match Client::open(&node) {
            Ok(c) => break c,
            Err(e) if opened.elapsed() >= timeout => return Err(no_driver(e.to_string())),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    };
    crate::run::install_stop_signal();
    let (mut n, mut gaps, mut last_seq) = (0u64, 0u64, None::<u64>);
    let mut last_event = Instant::now();
    let mut stopped = false;
    while !stopped && !crate::run::stop_flag().load(std::sync::atomic::Ordering::Relaxed) {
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
                bridges::wire::command_kind_name(e.command_kind),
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
