//! Outputs to motion-platform controllers (issue 18): each output is a
//! thread of its own, fed the loop's frames through a bounded handoff, that
//! speaks one controller's protocol over UDP or a serial port and reports
//! the controller's health back to the executive as commands.
//!
//! - [`moog`]: Moog 6DOF2000E-class, DOF mode over UDP.
//! - [`motion4sim`]: motion4sim-class, Position and Direct modes.
//! - [`template`]: a user-defined frame (SimTools / FlyPT Mover / SimHub style).

pub mod link;
pub mod moog;
pub mod moog_fsm;
pub mod motion4sim;
pub mod sample;
pub mod spec;
pub mod template;
pub mod thread;
