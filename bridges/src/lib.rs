//! bridges: everything between the loop and the world. The drain thread,
//! iceoryx2 (motion out, commands in, events out), ROS 2 through ros2-client,
//! and command intake with its validation. Nothing here runs inside a tick
//! except [`iox::MotionPublisher`] and [`fanout::LoopSink`], which do not
//! allocate or block.

pub mod client;
pub mod control;
pub mod diag;
pub mod drain;
pub mod fanout;
pub mod flights;
pub mod intake;
pub mod iox;
pub mod ros;
pub mod wire;
