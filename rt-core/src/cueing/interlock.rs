//! The platform controllers' health in the safety loop (issue 18).
//!
//! An output thread that drives a real controller (Moog, motion4sim, …)
//! reports what it sees as a command, [`crate::CommandKind::Output`], so that
//! every change is applied at a tick boundary, stamped, recorded and
//! re-simulated bit for bit like any other command. The stage keeps two
//! bit sets, one bit per output:
//!
//! - `hold`: the output is not ready (still connecting, or faulted):
//!   engage is refused, naming the output and why;
//! - `fault`: the controller faulted (a fault state, an unexpected state,
//!   silence past the watchdog, garbage past the threshold, a send that
//!   failed): the platform was e-stopped when it happened, and every frame
//!   carries `PLATFORM_FAULT` until the output reports the controller ready.
//!
//! Nothing here reads the clock or the network: the output threads decide,
//! the stage only applies.

/// What an output reports about its controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum OutputHealth {
    /// Not ready yet (connecting, or the controller not idle): engage refused.
    Waiting,
    /// Ready: engage allowed (as far as this output is concerned).
    Ready,
    /// Faulted: e-stop now, `PLATFORM_FAULT` in every frame, engage refused.
    Fault,
}

impl OutputHealth {
    /// Wire code (recordings): 0 waiting, 1 ready, 2 fault.
    pub fn code(self) -> u8 {
        match self {
            Self::Waiting => 0,
            Self::Ready => 1,
            Self::Fault => 2,
        }
    }

    /// From the wire code.
    pub fn of_code(code: u8) -> Option<Self> {
        Some(match code {
            0 => Self::Waiting,
            1 => Self::Ready,
            2 => Self::Fault,
            _ => return None,
        })
    }

    /// Name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Waiting => "waiting",
            Self::Ready => "ready",
            Self::Fault => "fault",
        }
    }
}

/// Why an output changed its health.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum OutputCause {
    /// Started: no answer from the controller yet.
    Connecting = 0,
    /// The controller answers and is idle (or the output has no feedback).
    Healthy = 1,
    /// The controller reports a fault state or latched faults.
    ControllerFault = 2,
    /// The controller is in a state the sequence does not expect.
    UnexpectedState = 3,
    /// No valid answer for longer than the watchdog time.
    Silent = 4,
    /// Malformed answers past the threshold.
    Garbage = 5,
    /// Sending to the controller failed.
    SendFailed = 6,
    /// The controller did not reach engaged in time.
    EngageTimeout = 7,
    /// The controller did not reach idle after park in time.
    ParkTimeout = 8,
    /// The platform moved before the controller was engaged.
    NotEngaged = 9,
    /// Frames were lost before the output took them (its thread stalled
    /// for its handoff's whole depth).
    FramesLost = 10,
    /// A sample was not a finite number.
    NotFinite = 11,
    /// The output's thread stopped (panicked) or stalled (no poll within
    /// its watchdog: reported by the control thread).
    OutputStopped = 12,
    /// The controller is still parking.
    ControllerBusy = 13,
}

impl OutputCause {
    /// All causes, in code order.
    pub const ALL: [Self; 14] = [
        Self::Connecting,
        Self::Healthy,
        Self::ControllerFault,
        Self::UnexpectedState,
        Self::Silent,
        Self::Garbage,
        Self::SendFailed,
        Self::EngageTimeout,
        Self::ParkTimeout,
        Self::NotEngaged,
        Self::FramesLost,
        Self::NotFinite,
        Self::OutputStopped,
        Self::ControllerBusy,
    ];

    /// From the wire code.
    pub fn of_code(code: u8) -> Option<Self> {
        Self::ALL.get(code as usize).copied()
    }

    /// What it means, for events and diagnostics.
    pub fn text(self) -> &'static str {
        match self {
            Self::Connecting => "waiting for the controller's first answer",
            Self::Healthy => "controller healthy",
            Self::ControllerFault => "the controller reports a fault",
            Self::UnexpectedState => "the controller is in an unexpected state",
            Self::Silent => "no answer from the controller within the watchdog time",
            Self::Garbage => "malformed answers from the controller past the threshold",
            Self::SendFailed => "sending to the controller failed",
            Self::EngageTimeout => "the controller did not engage in time",
            Self::ParkTimeout => "the controller did not park in time",
            Self::NotEngaged => "the platform moved before the controller was engaged",
            Self::FramesLost => "frames were lost before the output took them",
            Self::NotFinite => "a sample was not a finite number",
            Self::OutputStopped => "the output's thread stopped or stalled",
            Self::ControllerBusy => "the controller is still parking",
        }
    }
}

/// One output's report: which output (its index in the run's list; shown
/// 1-based, as the run's start lines number them), its health, and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct OutputChange {
    /// Index of the output in the run (0-based; at most 31).
    pub output: u8,
    /// What it reports.
    pub health: OutputHealth,
    /// Why.
    pub cause: OutputCause,
}

/// Most outputs a run may have (one bit each).
pub const MAX_OUTPUTS: usize = 32;

/// The executive's command id of output `i`'s reports (well above any
/// sender's).
pub fn command_id(output: u8) -> u64 {
    u64::MAX - 1 - u64::from(output)
}

impl std::fmt::Display for OutputChange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "output {} {}: {}",
            u32::from(self.output) + 1,
            self.health.name(),
            self.cause.text()
        )
    }
}

/// The stage's record of its outputs (module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Interlock {
    hold: u32,
    fault: u32,
    causes: [Option<OutputCause>; MAX_OUTPUTS],
}

impl Interlock {
    /// Applies a report; returns true when it asks for an e-stop (a fault).
    pub fn apply(&mut self, c: OutputChange) -> bool {
        let bit = 1u32 << (c.output as usize % MAX_OUTPUTS);
        let slot = c.output as usize % MAX_OUTPUTS;
        match c.health {
            OutputHealth::Waiting => {
                self.hold |= bit;
                self.fault &= !bit;
                self.causes[slot] = Some(c.cause);
                false
            }
            OutputHealth::Ready => {
                self.hold &= !bit;
                self.fault &= !bit;
                self.causes[slot] = None;
                false
            }
            OutputHealth::Fault => {
                self.hold |= bit;
                self.fault |= bit;
                self.causes[slot] = Some(c.cause);
                true
            }
        }
    }

    /// Some output faulted and has not reported ready since.
    pub fn faulted(&self) -> bool {
        self.fault != 0
    }

    /// The first output that holds engage back: (index, faulted, cause).
    pub fn holding(&self) -> Option<(u8, bool, OutputCause)> {
        if self.hold == 0 {
            return None;
        }
        let i = self.hold.trailing_zeros() as usize;
        Some((
            i as u8,
            self.fault & (1 << i) != 0,
            self.causes[i].unwrap_or(OutputCause::Connecting),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(output: u8, health: OutputHealth, cause: OutputCause) -> OutputChange {
        OutputChange {
            output,
            health,
            cause,
        }
    }

    #[test]
    fn waiting_holds_without_fault_and_fault_asks_for_an_estop() {
        let mut i = Interlock::default();
        assert_eq!(i.holding(), None);
        assert!(!i.apply(ch(1, OutputHealth::Waiting, OutputCause::Connecting)));
        assert_eq!(i.holding(), Some((1, false, OutputCause::Connecting)));
        assert!(!i.faulted());
        assert!(i.apply(ch(0, OutputHealth::Fault, OutputCause::Silent)));
        assert!(i.faulted());
        assert_eq!(i.holding(), Some((0, true, OutputCause::Silent)));
        assert!(!i.apply(ch(0, OutputHealth::Ready, OutputCause::Healthy)));
        assert!(!i.faulted());
        assert_eq!(i.holding(), Some((1, false, OutputCause::Connecting)));
        i.apply(ch(1, OutputHealth::Ready, OutputCause::Healthy));
        assert_eq!(i.holding(), None);
    }

    #[test]
    fn codes_round_trip() {
        for h in [
            OutputHealth::Waiting,
            OutputHealth::Ready,
            OutputHealth::Fault,
        ] {
            assert_eq!(OutputHealth::of_code(h.code()), Some(h));
        }
        assert_eq!(OutputHealth::of_code(3), None);
        for c in OutputCause::ALL {
            assert_eq!(OutputCause::of_code(c as u8), Some(c));
        }
        assert_eq!(OutputCause::of_code(OutputCause::ALL.len() as u8), None);
    }
}
