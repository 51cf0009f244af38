//! Command intake: validates [`CommandRecord`]s from any transport, turns
//! them into executive [`Command`]s on the lock-free queue, and turns the
//! executive's [`Event`]s back into [`EventRecord`]s addressed to the sender.
//!
//! Runs on the control thread, never on the loop thread. What it checks, in
//! this order, each failure a `REJECTED` event naming the problem and counted:
//! 1. rate: at most [`IntakeConfig::rate_per_s`] commands per second with a
//!    burst of [`IntakeConfig::burst`] per sender (a token bucket for each of
//!    up to [`MAX_SENDER_BUCKETS`] senders, one shared by any further ones),
//!    so a flooding console does not lock out the others. Beyond that a
//!    command is rejected `RATE_LIMITED`; the first [`EVENTS_PER_FLOOD_WINDOW`] of a
//!    one-second window get an event each, the rest are counted and reported
//!    in one `FLOOD` event per window, so a flood cannot flood the event
//!    stream either;
//! 2. form: version, kind, timing, flags, reserved fields, program length;
//! 3. elevation: non-finite or outside [0°, 90°] is `BAD_ANGLE`; so is an
//!    elevation that differs from the one the running model is built for
//!    by more than [`IntakeConfig::elevation_tolerance_rad`] (the model's
//!    matrices depend on it; re-laying the launcher needs another profile);
//! 4. times: negative times, and programs longer than 600 s, are `BAD_TIME`;
//!    times before the current tick `IN_THE_PAST`; after the run's last tick
//!    `BEYOND_END` (for programs, the whole program is refused if any shot
//!    would be);
//! 5. programs: an unknown name is `UNKNOWN_PROGRAM`; a program is sent only
//!    if the queue has room for all its shots (`QUEUE_FULL`) and the
//!    executive's table of scheduled commands will have room for them
//!    (`PENDING_FULL`, counting every command sent and not yet applied,
//!    rejected or cancelled), so a program is never cut in half.
//!
//! Relative times (`NOW` programs, `AFTER`) start [`IntakeConfig::lead_ticks`]
//! after the tick the loop has reached, so every shot of a program lands on
//! the ticks its offsets say even though the control thread lags the loop.
//!
//! [`Command`]: rt_core::command::Command
//! [`Event`]: rt_core::command::Event

mod check;
mod rate;
mod records;
mod state;

#[cfg(test)]
mod fixtures;

pub use check::MAX_PROGRAM_SPAN_NS;
pub use rate::{EVENTS_PER_FLOOD_WINDOW, MAX_SENDER_BUCKETS};
pub use records::{round_exit_record, round_impact_record};

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use rt_core::command::CommandSender;
use rt_core::time::tick_at_or_after;

use crate::wire::{CommandRecord, EventRecord, reason};
use records::rejected;
pub use state::{Intake, IntakeConfig, IntakeStats, IsolationCheck, NamedProgram};

impl Intake {
    /// An intake feeding `tx`; `progress` is the executive's next tick.
    pub fn new(cfg: IntakeConfig, tx: CommandSender, progress: Arc<AtomicU64>) -> Self {
        Self {
            next_id: cfg.first_id,
            own_pending: cfg.first_id.saturating_sub(1) as usize,
            cfg,
            tx,
            progress,
            inflight: HashMap::new(),
            buckets: HashMap::new(),
            window_start_ns: 0,
            window_limited: 0,
            stats: IntakeStats::default(),
        }
    }

    /// Counters so far.
    pub fn stats(&self) -> IntakeStats {
        self.stats
    }

    /// The tick length, ns.
    pub fn dt_ns(&self) -> u64 {
        self.cfg.dt_ns
    }

    /// The next tick the loop will execute.
    pub fn now_tick(&self) -> u64 {
        self.progress.load(Ordering::Acquire)
    }

    /// Rejects a record because the driver is stopping: counted, and through
    /// the same rate limit and flood summary as any other rejection.
    pub fn reject_stopping(
        &mut self,
        rec: &CommandRecord,
        now_ns: u64,
        out: &mut impl FnMut(EventRecord),
    ) {
        self.stats.received += 1;
        self.stats.rejected += 1;
        let now_tick = self.now_tick();
        if !self.take_token(rec.sender, now_ns) {
            self.stats.rate_limited += 1;
            self.window_limited += 1;
            if self.window_limited > EVENTS_PER_FLOOD_WINDOW {
                return;
            }
        }
        out(rejected(
            rec,
            now_tick,
            reason::STOPPING,
            "the driver is stopping",
        ));
    }

    /// The tick of sim time `ns` (rounded up to a tick boundary).
    fn tick_of(&self, ns: u64) -> u64 {
        tick_at_or_after(ns, self.cfg.dt_ns)
    }

    /// Takes one record received at monotonic time `now_ns`. Immediate
    /// rejections go to `out`; accepted commands produce their events later,
    /// through [`Intake::translate`].
    pub fn submit(&mut self, rec: &CommandRecord, now_ns: u64, out: &mut impl FnMut(EventRecord)) {
        self.stats.received += 1;
        let now_tick = self.progress.load(Ordering::Acquire);
        if !self.take_token(rec.sender, now_ns) {
            self.stats.rejected += 1;
            self.stats.rate_limited += 1;
            self.window_limited += 1;
            if self.window_limited <= EVENTS_PER_FLOOD_WINDOW {
                out(rejected(
                    rec,
                    now_tick,
                    reason::RATE_LIMITED,
                    &format!(
                        "rate limit: more than {} commands/s (burst {})",
                        self.cfg.rate_per_s, self.cfg.burst
                    ),
                ));
            }
            return;
        }
        match self.check_and_send(rec, now_tick) {
            Ok(()) => self.stats.forwarded += 1,
            Err((code, text)) => {
                self.stats.rejected += 1;
                out(rejected(rec, now_tick, code, &text));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! The intake's whole path, record to command to event.

    use super::fixtures::{intake, submit};
    use super::*;
    use crate::wire::{command_kind, event_kind, timing};
    use rt_core::command::{CommandKind, Event, When};

    #[test]
    fn a_fire_at_a_time_becomes_a_command_at_its_tick() {
        let (mut i, rx, _) = intake(16);
        let r = CommandRecord::new(command_kind::FIRE, 7, 1, timing::AT, 2_000_000_000);
        assert!(submit(&mut i, &r, 0).is_empty());
        let c = rx.pop().expect("queued");
        assert_eq!(c.when, When::AtTick(2000));
        assert_eq!(c.kind, CommandKind::Fire);
        let e = i.translate(&Event::Accepted {
            tick: 2000,
            command: c,
        });
        assert_eq!(
            (e.kind, e.sender, e.request_id, e.tick),
            (event_kind::ACCEPTED, 7, 1, 2000)
        );
    }
}
