//! Commands into the executive and events out of it.
//!
//! Commands enter through a bounded lock-free queue (crossbeam `ArrayQueue`)
//! from any thread and take effect at a tick boundary. Every command that
//! takes effect is stamped with its tick: the list of [`StampedCommand`]s
//! (plus dropped ticks) is the run log that makes a run reproducible.
//!
//! Order at one tick: commands due at the same tick apply sorted by
//! `(kind, id)` — `EStop`, `Output`, `Reset`, `Abort`, `Engage`, `Park`, `Fire`, then by the sender's
//! id — so the result does not depend on which thread sent first. An `Abort`
//! cancels every pending fire, including one due at the same tick (abort
//! wins). A `Reset` cancels the fires scheduled for later ticks; fires due at
//! its own tick apply after it, on the rested model.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crossbeam::queue::ArrayQueue;

use crate::cueing::PlatformRefusal;
use crate::model::ModelRefusal;

/// What a command does. The declaration order is the application order of
/// commands due at the same tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CommandKind {
    /// Platform emergency stop: ramp to neutral, then down to park; engage
    /// is refused until parked. Applies first at its tick.
    EStop,
    /// An output's report on its platform controller (issue 18; sent by the
    /// output threads only, never from the command services): a fault
    /// e-stops the platform, and engage is refused until the output reports
    /// ready ([`crate::cueing::interlock`]). Applied as the executive takes
    /// it from the queue, before the tick's scheduled commands and never
    /// through their table (so a full table cannot drop a fault); when
    /// scheduled directly it applies right after `EStop`.
    Output(crate::cueing::OutputChange),
    /// Return the model to rest and cancel fires scheduled for later ticks.
    Reset,
    /// Stop launch programs and cancel every pending fire.
    Abort,
    /// Platform: parked → engaging → active. Before `Park`, so a park at
    /// the same tick wins.
    Engage,
    /// Platform: → parking → parked.
    Park,
    /// Launch.
    Fire,
    /// Launch at laying `n` of the model (a program's elevation and
    /// traverse; 0 is the profile's own, the same as `Fire`).
    FireLaid(u8),
    /// The model's vibro-isolation: a mode and, if given, the gains (the
    /// WW-4's mounts). Checked before it is sent (a gain that makes the
    /// loop unstable never reaches the executive); applied at its tick.
    SetIsolation(IsolationSetting),
}

pub use crate::model::IsolationSetting;

/// The fault of output `output` whose thread stopped polling, as the
/// control thread reports it on the thread's behalf (issue 18).
pub fn output_stall_report(output: u8) -> Command {
    use crate::cueing::{OutputCause, OutputChange, OutputHealth};
    Command {
        kind: CommandKind::Output(OutputChange {
            output,
            health: OutputHealth::Fault,
            cause: OutputCause::OutputStopped,
        }),
        when: When::Now,
        id: crate::cueing::interlock::command_id(output),
    }
}

impl CommandKind {
    /// A launch (`Fire` or `FireLaid`).
    pub fn is_fire(self) -> bool {
        matches!(self, Self::Fire | Self::FireLaid(_))
    }
}

impl std::fmt::Display for CommandKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::EStop => "estop",
            Self::Output(_) => "output",
            Self::Reset => "reset",
            Self::Abort => "abort",
            Self::Engage => "engage",
            Self::Park => "park",
            Self::Fire | Self::FireLaid(_) => "fire",
            Self::SetIsolation(_) => "set-isolation",
        })
    }
}

/// When a command is to take effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum When {
    /// At the next tick boundary the executive reaches.
    Now,
    /// At this tick (sim time `tick * dt_ns`).
    AtTick(u64),
}

/// A command as sent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Command {
    /// What to do.
    pub kind: CommandKind,
    /// When.
    pub when: When,
    /// Sender-chosen id, echoed in the events about this command.
    pub id: u64,
}

/// A command as it took effect: the unit of the reproducible run log.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct StampedCommand {
    /// Tick at which it took effect.
    pub tick: u64,
    /// What it did.
    pub kind: CommandKind,
    /// The sender's id.
    pub id: u64,
}

/// Why the executive did not accept a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RejectReason {
    /// The requested tick has already been executed.
    InThePast {
        /// Requested tick.
        requested: u64,
        /// The tick being executed when the command arrived.
        now: u64,
    },
    /// The requested tick lies beyond the end of this run.
    BeyondEnd {
        /// Requested tick.
        requested: u64,
        /// Last tick of the run.
        last: u64,
    },
    /// The fixed-size table of scheduled commands is full.
    PendingFull {
        /// Its capacity.
        capacity: usize,
    },
    /// The model refused it at its tick.
    Model(ModelRefusal),
    /// The motion platform refused it at its tick.
    Platform(PlatformRefusal),
}

impl std::fmt::Display for RejectReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::InThePast { requested, now } => {
                write!(
                    f,
                    "requested tick {requested} is in the past (now at tick {now})"
                )
            }
            Self::BeyondEnd { requested, last } => {
                write!(
                    f,
                    "requested tick {requested} is after the run's last tick {last}"
                )
            }
            Self::PendingFull { capacity } => {
                write!(f, "{capacity} commands are already scheduled")
            }
            Self::Model(r) => write!(f, "model refused: {r}"),
            Self::Platform(r) => write!(f, "platform refused: {r}"),
        }
    }
}

/// A non-finite value caught at a tick boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultKind {
    /// The model's output had a NaN or infinity.
    NonFiniteOutput,
    /// The model's state had a NaN or infinity.
    NonFiniteState,
}

/// What the executive reports, through the bounded event handoff.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    /// A command was taken into the table of scheduled commands; it will
    /// take effect at `tick` unless cancelled (or refused then by the model).
    Accepted {
        /// The tick it is scheduled for.
        tick: u64,
        /// The command.
        command: Command,
    },
    /// A command took effect.
    Applied(StampedCommand),
    /// A command was rejected.
    Rejected {
        /// Tick at which it was rejected.
        tick: u64,
        /// The command.
        command: Command,
        /// Why.
        reason: RejectReason,
    },
    /// A scheduled fire was cancelled by an abort or reset.
    Cancelled {
        /// Tick of the cancelling command.
        tick: u64,
        /// The cancelled command.
        command: Command,
    },
    /// A non-finite value was caught; the model was reset to rest.
    Fault {
        /// Tick.
        tick: u64,
        /// What was non-finite.
        kind: FaultKind,
    },
    /// Ticks `first ..= first + count - 1` were dropped.
    Dropped {
        /// First dropped tick.
        first: u64,
        /// How many.
        count: u64,
    },
    /// The motion platform reached parked during `tick`, after a park, an
    /// e-stop or a watchdog park: what started it and how long it took.
    Parked {
        /// The tick it parked in.
        tick: u64,
        /// Cause, measured ticks and the profile's bound.
        report: crate::cueing::ParkReport,
    },
    /// A round left its tube during `tick` (its flight follows off the loop).
    RoundExit {
        /// The tick whose step it left in.
        tick: u64,
        /// The launcher's state at exit.
        exit: crate::model::RoundExit,
    },
    /// The weapon's cycle stopped during `tick` (a grenade stuck in the
    /// bore, a bolt that did not return): the burst ended.
    Stoppage {
        /// The tick whose step it happened in.
        tick: u64,
        /// What happened.
        stoppage: crate::model::Stoppage,
    },
    /// A physical end stop was struck during `tick`.
    StopStruck {
        /// The tick whose step it happened in.
        tick: u64,
        /// Which, and how hard.
        strike: crate::model::StopStrike,
    },
    /// A step of an automatic weapon's cycle during `tick`.
    Mechanism {
        /// The tick whose step it happened in.
        tick: u64,
        /// What, for which round.
        mechanism: crate::model::Mechanism,
    },
}

/// Sending side of the command queue; cheap to clone, usable from any thread.
#[derive(Clone)]
pub struct CommandSender {
    queue: Arc<ArrayQueue<Command>>,
    overflows: Arc<AtomicU64>,
}

/// Receiving side, owned by the executive.
pub struct CommandReceiver {
    queue: Arc<ArrayQueue<Command>>,
    overflows: Arc<AtomicU64>,
}

/// The queue was full; the command was not sent (and was counted).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("command queue full: the driver is not draining commands as fast as they arrive")]
pub struct QueueFull(pub Command);

/// A bounded lock-free command queue of `capacity` commands.
pub fn command_queue(capacity: usize) -> (CommandSender, CommandReceiver) {
    let queue = Arc::new(ArrayQueue::new(capacity.max(1)));
    let overflows = Arc::new(AtomicU64::new(0));
    (
        CommandSender {
            queue: queue.clone(),
            overflows: overflows.clone(),
        },
        CommandReceiver { queue, overflows },
    )
}

impl CommandSender {
    /// Sends without blocking; a full queue returns the command and counts an overflow.
    pub fn send(&self, command: Command) -> Result<(), QueueFull> {
        self.queue.push(command).map_err(|c| {
            self.overflows.fetch_add(1, Ordering::Relaxed);
            QueueFull(c)
        })
    }
}

impl CommandSender {
    /// Free places in the queue now (exact when this is the only sender).
    pub fn free_slots(&self) -> usize {
        self.queue.capacity() - self.queue.len()
    }

    /// Commands refused because the queue was full.
    pub fn overflows(&self) -> u64 {
        self.overflows.load(Ordering::Relaxed)
    }
}

impl CommandReceiver {
    /// Takes one command, if any. Lock-free, no allocation.
    #[inline]
    pub fn pop(&self) -> Option<Command> {
        self.queue.pop()
    }

    /// Commands refused because the queue was full.
    pub fn overflows(&self) -> u64 {
        self.overflows.load(Ordering::Relaxed)
    }
}

/// A bounded lock-free handoff of `T` from the loop thread to a slow consumer,
/// counting what it could not take.
pub struct Handoff<T> {
    queue: ArrayQueue<T>,
    overflows: AtomicU64,
}

impl<T> Handoff<T> {
    /// A handoff holding at most `capacity` items.
    pub fn new(capacity: usize) -> Arc<Self> {
        Arc::new(Self {
            queue: ArrayQueue::new(capacity.max(1)),
            overflows: AtomicU64::new(0),
        })
    }

    /// Pushes without blocking; when full the item is dropped and counted.
    #[inline]
    pub fn push(&self, item: T) -> bool {
        match self.queue.push(item) {
            Ok(()) => true,
            Err(_) => {
                self.overflows.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Takes the oldest item, if any.
    #[inline]
    pub fn pop(&self) -> Option<T> {
        self.queue.pop()
    }

    /// Items dropped because the handoff was full.
    pub fn overflows(&self) -> u64 {
        self.overflows.load(Ordering::Relaxed)
    }

    /// Items waiting.
    pub fn len(&self) -> usize {
        self.queue.len()
    }

    /// Nothing waiting.
    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_queue_refuses_and_counts() {
        let (tx, rx) = command_queue(2);
        let c = Command {
            kind: CommandKind::Fire,
            when: When::Now,
            id: 1,
        };
        assert!(tx.send(c).is_ok());
        assert!(tx.send(c).is_ok());
        assert_eq!(tx.send(c), Err(QueueFull(c)));
        assert_eq!(rx.overflows(), 1);
        assert_eq!(rx.pop(), Some(c));
    }

    #[test]
    fn reset_sorts_before_abort_before_fire() {
        assert!(CommandKind::Reset < CommandKind::Abort);
        assert!(CommandKind::Abort < CommandKind::Fire);
    }

    #[test]
    fn a_full_handoff_drops_and_counts() {
        let h = Handoff::new(1);
        assert!(h.push(1u32));
        assert!(!h.push(2));
        assert_eq!(h.overflows(), 1);
        assert_eq!(h.pop(), Some(1));
    }
}
