//! A command client of a running driver over iceoryx2: sends one command
//! record and waits for the driver's acknowledgement — a fire now, an
//! abort, a reset or a platform command when the loop applied it; a fire
//! at a time or a program when every shot was scheduled.

use std::time::{Duration, Instant};

use rt_core::time::format_ns_as_s;

use crate::iox::{self, Client};
use crate::wire::{CommandRecord, EventRecord, command_kind, event_kind, timing};

/// Why a command was not acknowledged.
#[derive(Debug, thiserror::Error)]
pub enum CommandFailure {
    /// No driver runs, or none answered in time.
    #[error("{0}")]
    NoDriver(String),
    /// The driver rejected (or cancelled) it, with its reason.
    #[error("{0}")]
    Rejected(String),
}

/// A sender id for this process: its pid and the clock's nanoseconds,
/// never 0.
pub fn sender_id() -> u64 {
    let pid = std::process::id() as u64;
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos() as u64);
    (pid << 32) | (nanos & 0xffff_ffff) | 1
}

fn describe(rec: &CommandRecord) -> String {
    crate::wire::command_kind_name(rec.kind).to_string()
}

fn scheduled_text(e: &EventRecord, accepted: u32) -> String {
    if accepted > 1 {
        format!("{accepted} shots scheduled, the last {}", e.text())
    } else {
        e.text()
    }
}

/// Sends `rec` and waits up to `timeout` for its acknowledgement; gives
/// the line that says what happened (`fire: applied at tick …`).
pub fn command(rec: &CommandRecord, timeout: Duration) -> Result<String, CommandFailure> {
    let no_driver = |e: iox::IoxError| CommandFailure::NoDriver(e.to_string());
    let node = iox::node(&format!("launchsim-client-{}", std::process::id())).map_err(no_driver)?;
    let client = Client::open(&node).map_err(no_driver)?;
    let receivers = client.send(rec).map_err(no_driver)?;
    if receivers == 0 {
        return Err(CommandFailure::NoDriver(
            "no launchsim driver is listening on launchsim/command".into(),
        ));
    }
    let deadline = Instant::now() + timeout;
    let scheduled_is_enough = rec.timing != timing::NOW || rec.kind == command_kind::PROGRAM;
    let mut accepted = 0u32;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(CommandFailure::NoDriver(format!(
                "no acknowledgement from the driver within {}",
                format_ns_as_s(timeout.as_nanos() as u64)
            )));
        }
        let events = client
            .wait_events(left.min(Duration::from_millis(100)))
            .map_err(no_driver)?;
        for e in events
            .iter()
            .filter(|e| e.sender == rec.sender && e.request_id == rec.request_id)
        {
            match e.kind {
                event_kind::REJECTED | event_kind::CANCELLED => {
                    return Err(CommandFailure::Rejected(format!(
                        "{} {}: {}",
                        describe(rec),
                        e.kind_name(),
                        e.text()
                    )));
                }
                event_kind::ACCEPTED => {
                    accepted += 1;
                    if scheduled_is_enough && accepted >= e.shots.max(1) {
                        return Ok(format!(
                            "{}: {}",
                            describe(rec),
                            scheduled_text(e, accepted)
                        ));
                    }
                }
                event_kind::APPLIED if !scheduled_is_enough => {
                    return Ok(format!("{}: {}", describe(rec), e.text()));
                }
                _ => {}
            }
        }
    }
}
