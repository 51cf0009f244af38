//! driver: the runners that wire the executive to its threads and bridges.
//!
//! - [`plan`]: a run request resolved into a plan (profile, platform, tick,
//!   commands in tick order); the loop thread's real-time options;
//! - [`offline`]: `launchsim sim` — the executive on a virtual clock;
//! - [`paced`]: `launchsim run` — the loop thread with the control, ROS 2,
//!   recorder, flight and drain threads, started, joined and reported;
//! - [`collector`]: what the drain thread gathers and the run's report;
//! - [`resim`] and [`replay`]: a recording re-simulated bit for bit, or
//!   republished as recorded;
//! - [`outputs`]: the outputs to platform controllers of a paced run;
//! - `run_record` and `bridge_summary`: what a paced run records about
//!   itself (its recording's metadata) and its bridges' summary lines;
//! - [`signal`]: SIGINT/SIGTERM as a stop flag that every runner polls.
//!
//! Nothing here parses a command line or prints: the binary does (it hands
//! in a `say` callback for the lines a paced run tells while it starts, and
//! a [`Progress`] callback for long work).

/// `writeln!` into a `String` (which cannot fail); the modules below use it
/// with `std::fmt::Write` in scope.
macro_rules! line {
    ($out:expr, $($t:tt)*) => {{
        let _ = writeln!($out, $($t)*);
    }};
}

mod bridge_summary;
pub mod collector;
pub mod error;
pub mod offline;
pub mod outputs;
pub mod paced;
pub mod plan;
pub mod replay;
pub mod resim;
mod run_record;
pub mod signal;
pub mod view;

pub mod progress;

pub use error::{Error, Result};
pub use plan::{Plan, RtArgs, RunRequest, cueing, plan};
pub use progress::Progress;
