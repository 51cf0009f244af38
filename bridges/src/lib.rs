//! bridges: everything between the loop and the world. The drain thread,
//! iceoryx2 (motion out, commands in, events out), ROS 2 through ros2-client,
//! and command intake with its validation. Nothing here runs inside a tick
//! except [`fanout::LoopSink`] and [`motion_thread::MotionOutlet`], which push
//! into bounded handoffs: no allocation, no lock, no I/O. iceoryx2's motion
//! publisher runs on a thread of its own ([`motion_thread`]).

pub mod client;
pub mod control;
pub mod diag;
pub mod drain;
pub mod fanout;
pub mod flights;
pub mod intake;
pub mod iox;
pub mod motion_thread;
pub mod ros;
pub mod status;
pub mod wire;
