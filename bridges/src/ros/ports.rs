//! What flows into and out of the ROS thread.

use std::sync::Arc;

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
