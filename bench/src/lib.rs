//! launchsim-bench: the measurements behind BENCHMARKS.md, apart from the
//! product's verbs, run as `launchsim bench …` (the binary hands the
//! subcommand over) and by the scripts beside this crate (`bench/*.sh`).
//!
//! A bench is a measuring tool, not a library other code builds on: it
//! reports through `anyhow` like the binary does.

/// Prints a line on stdout; a closed stdout drops it (as the binary's).
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

pub mod bm21;
pub mod cueing;
pub mod looping;
pub mod record;
pub mod tick;
pub mod transport;

use anyhow::Result;
use clap::{Args, Subcommand};

/// `launchsim bench`.
#[derive(Args, Clone, Debug)]
pub struct BenchArgs {
    /// Which benchmark.
    #[command(subcommand)]
    pub what: BenchWhat,
}

/// Which benchmark.
#[derive(Subcommand, Clone, Debug)]
pub enum BenchWhat {
    /// Wake-up latency and tick compute time of the paced loop.
    Loop(crate::looping::LoopArgs),
    /// A tick's cost apart from the machine: `loop`'s work run offline N
    /// times, each tick's least time.
    Tick(crate::tick::TickArgs),
    /// Flood a running driver with malformed and out-of-range commands (iceoryx2).
    Flood(crate::transport::FloodArgs),
    /// Tick-to-subscriber latency of the motion stream, in this (other) process.
    IoxLatency(crate::transport::LatencyArgs),
    /// The bare iceoryx2 pair's publisher (compare with a driver).
    IoxBarePub(crate::transport::BarePubArgs),
    /// The bare ros2-client pair's Imu publisher (compare with a driver).
    RosBarePub(crate::transport::BarePubArgs),
    /// The MCAP recorder's sustained rate.
    Recorder(crate::record::RecorderBenchArgs),
    /// Cost of the cueing stage and safety gate per tick.
    Cueing(crate::cueing::CueingBenchArgs),
    /// The Table 2 sweep on the BM-21's vertical model, one thread (bench/vertical-vs-scipy.sh).
    VerticalSweep(crate::bm21::VerticalSweepArgs),
}

/// Runs the bench `a` names.
pub fn run(a: BenchArgs) -> Result<()> {
    match a.what {
        BenchWhat::Loop(a) => crate::looping::run(a),
        BenchWhat::Tick(a) => crate::tick::run(a),
        BenchWhat::Flood(a) => crate::transport::flood(a),
        BenchWhat::IoxLatency(a) => crate::transport::iox_latency(a),
        BenchWhat::IoxBarePub(a) => crate::transport::iox_bare_pub(a),
        BenchWhat::RosBarePub(a) => crate::transport::ros_bare_pub(a),
        BenchWhat::Recorder(a) => crate::record::run(a),
        BenchWhat::Cueing(a) => crate::cueing::run(a),
        BenchWhat::VerticalSweep(a) => crate::bm21::run(a),
    }
}
