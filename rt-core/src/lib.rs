//! rt-core: the real-time heart of launchsim.
//!
//! The executive ticks a launch-dynamics [`Model`] at a fixed integer step,
//! paced on CLOCK_MONOTONIC or offline on a virtual clock, and produces one
//! [`MotionFrame`] per tick. Commands enter through a bounded lock-free queue
//! and take effect at tick boundaries; frames and events leave through bounded
//! lock-free handoffs. Nothing in a tick allocates, locks, logs or does I/O.

pub mod command;
pub mod cueing;
pub mod discrete;
pub mod executive;
pub mod frame;
pub mod modal;
pub mod model;
pub mod pacing;
pub mod rt_alloc;
pub mod rt_setup;
pub mod settle;
pub mod stats;
pub mod summary;
pub mod time;

pub use command::{
    Command, CommandKind, CommandSender, Event, Handoff, StampedCommand, When, command_queue,
};
pub use executive::{Executive, FrameSink, NullSink, RunLog};
pub use frame::{BodyKinematics, MotionFrame};
pub use model::{LinearisedModel, Model, ModelOutput, ModelRefusal};
pub use pacing::{OverrunPolicy, run_paced};
pub use stats::{Histogram, LiveStats, LoopStats};
