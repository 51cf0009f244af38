//! What flows into and out of the ROS thread, and the sender ids its
//! commands carry.

use std::sync::Arc;
use std::time::Duration;

use rt_core::command::Handoff;
use rt_core::frame::MotionFrame;

use crate::diag::Diagnostics;
use crate::wire::{CommandRecord, EventRecord};

/// What flows into and out of the ROS thread.
pub struct RosPorts {
    /// Frames from the loop (its own handoff).
    pub frames: Arc<Handoff<MotionFrame>>,
    /// Events from the control thread.
    pub events: Arc<Handoff<EventRecord>>,
    /// Diagnostics snapshots from the control thread (about 1 Hz).
    pub diagnostics: Arc<Handoff<Diagnostics>>,
    /// Commands to the control thread.
    pub commands: Arc<Handoff<CommandRecord>>,
}

/// Sender id of commands from `~/command` in events (defined beside the
/// wire records: the intake refuses some kinds from it).
pub use crate::wire::ROS_TOPIC_SENDER;
/// Sender id of commands from the Trigger services in events.
pub const ROS_SERVICE_SENDER: u64 = 0x524f_5332_0000_0002;
/// How long a Trigger call waits for the loop's acknowledgement.
pub const SERVICE_TIMEOUT: Duration = Duration::from_secs(2);
