//! The clients of a running driver over iceoryx2 — `fire`, `abort`,
//! `reset`, `engage`, `park`, `estop`, `pause`, `resume`, `step` — and
//! their exit codes: 0 only when the driver acknowledged the command
//! (bridges::client says when that is), 1 when it rejected it (the reason
//! is printed), 3 when no driver runs or none answered in time.

use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;

use bridges::client::{CommandFailure, command, sender_id};
use bridges::wire::{CommandRecord, timing};
use rt_core::time::parse_duration_ns;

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

/// A failure to reach a driver, with its exit code.
pub fn no_driver(message: String) -> anyhow::Error {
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
    #[arg(long, default_value = "2s", allow_hyphen_values = true)]
    pub timeout: String,
}

/// A `--timeout`-like option.
pub fn duration(s: &str, what: &str) -> Result<Duration> {
    Ok(Duration::from_nanos(
        parse_duration_ns(s).with_context(|| format!("{what} {s}"))?,
    ))
}

/// Opens a port of a driver that may be about to start: retries `open`
/// every 20 ms until `timeout`, then fails with the no-driver exit code.
pub fn open_within<T, E: std::fmt::Display>(
    timeout: Duration,
    mut open: impl FnMut() -> Result<T, E>,
) -> Result<T> {
    let opened = std::time::Instant::now();
    loop {
        match open() {
            Ok(t) => return Ok(t),
            Err(e) if opened.elapsed() >= timeout => return Err(no_driver(e.to_string())),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

/// Sends `rec`, waits for the acknowledgement, prints it.
pub fn send_and_wait(rec: &CommandRecord, timeout: &str) -> Result<()> {
    let timeout = duration(timeout, "--timeout")?;
    match command(rec, timeout) {
        Ok(line) => {
            out!("{line}");
            Ok(())
        }
        Err(CommandFailure::NoDriver(m)) => Err(no_driver(m)),
        Err(CommandFailure::Rejected(message)) => Err(ClientError {
            message,
            code: EXIT_REJECTED,
        }
        .into()),
    }
}

/// A command without arguments (`abort`, `reset`, `engage`, `park`, …).
pub fn simple(kind: u32, a: ClientArgs) -> Result<()> {
    let rec = CommandRecord::new(kind, sender_id(), 1, timing::NOW, 0);
    send_and_wait(&rec, &a.timeout)
}
