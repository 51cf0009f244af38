//! `launchsim`: the command line. Wiring only — one small file per verb
//! (its options, a call into a library crate, the printing): physics lives
//! in motion-profiles, the executive and the cueing stage in rt-core, the
//! wire in bridges, recordings in recordings, the runners in driver, the
//! studies, reports and plots in studies, the measurements in
//! launchsim-bench.

/// Prints a line on stdout. A stdout that went away (`launchsim sim … |
/// head`) is no reason to panic: the line is dropped (the verbs that do not
/// drive anything also die quietly of the SIGPIPE, see `main`).
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod args;
mod client;
mod console;
mod cueing_report;
mod echo;
mod events;
mod fire;
mod index;
mod inspect;
mod isolation;
mod listing;
mod modes;
mod progress;
mod recover;
mod replay;
mod resim;
mod run;
mod sim;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Keeps the system allocator out of the loop thread (see rt_core::rt_alloc).
#[global_allocator]
static GLOBAL: rt_core::rt_alloc::RtAllocator = rt_core::rt_alloc::RtAllocator;

/// Launch-dynamics motion driver for launcher-vehicle crew trainers.
#[derive(Parser)]
#[command(name = "launchsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Verb,
}

#[derive(Subcommand)]
enum Verb {
    /// Run paced in real time and print a summary (peaks, loop statistics).
    Run(Box<run::PacedArgs>),
    /// Run the same executive offline, as fast as the CPU allows.
    Sim(sim::SimArgs),
    /// Print the linearised model's natural frequencies, damping and dominant coordinates.
    Modes(modes::ModesArgs),
    /// List the bundled profiles (or, with --keys, every profile key with its unit and range).
    Profiles(listing::ProfilesArgs),
    /// Benchmarks (the bench crate): loop latency, bridges, recorder, cueing stage, the BM-21 vertical sweep.
    Bench(launchsim_bench::BenchArgs),
    /// Fire a launch (or a program) on the running driver; exit 0 when acknowledged.
    Fire(fire::FireArgs),
    /// Set the vibro-isolation (ww4) on the running driver; exit 0 when acknowledged.
    SetIsolation(isolation::IsolationArgs),
    /// Abort: cancel pending fires and programs on the running driver.
    Abort(client::ClientArgs),
    /// Reset the running driver's model to rest.
    Reset(client::ClientArgs),
    /// Engage the motion platform (parked → up to neutral → active).
    Engage(client::ClientArgs),
    /// Park the motion platform (a gentle stop, then straight down to park).
    Park(client::ClientArgs),
    /// Emergency-stop the motion platform (brake at once, then straight down to park; engage refused until parked).
    Estop(client::ClientArgs),
    /// List the bundled motion-platform profiles.
    Platforms,
    /// Parameter study of the profile's model: its declared cases (BM-21: salvo bounce and ranges; MFU: one launch's peaks and settling) over a key's values; table, CSV, plots.
    Sweep(sweep::SweepArgs),
    /// Offline launch through the cueing stage: vehicle vs platform motion per DOF, limit usage, margins, PNG and SVG figure.
    CueingReport(cueing_report::ReportArgs),
    /// Print live motion frames from the running driver (iceoryx2).
    Echo(echo::EchoArgs),
    /// Print the running driver's events (iceoryx2), checking their sequence numbers.
    Events(events::EventsArgs),
    /// Re-simulate a recording offline and compare every frame bit for bit.
    Resim(resim::ResimArgs),
    /// Rewrite a recording without footer (a crashed run) as a valid, indexed file.
    Recover(recover::RecoverArgs),
    /// Add per-chunk message indexes to closed recordings, in place (the driver does it per part).
    Index(index::IndexArgs),
    /// Summarise a recording: topics, launches with their peaks, loop statistics, drops; --plot draws the launches.
    Inspect(inspect::InspectArgs),
    /// Republish a recording on iceoryx2 and ROS 2, paced as recorded (or at --rate).
    Replay(replay::ReplayArgs),
    /// Pause a running replay.
    Pause(client::ClientArgs),
    /// Resume a paused replay.
    Resume(client::ClientArgs),
    /// Publish the next frame of a paused replay.
    Step(client::ClientArgs),
    /// The operator's console: the running driver live in the terminal, fire, program, park, e-stop (Space) from the keyboard.
    Console,
}

fn main() -> ExitCode {
    // Under mlockall freed heap stays resident unless it is unmapped: a
    // fixed mmap threshold (glibc raises it to each large block freed) maps
    // large blocks, and one arena (the brk heap, whose top glibc does return)
    // instead of one per thread, whose tops it cannot (NOTES.md, issue 16).
    // SAFETY: mallopt has no memory-safety preconditions.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
        libc::mallopt(libc::M_ARENA_MAX, 1);
    }
    let cli = Cli::parse();
    if !matches!(cli.command, Verb::Run(_) | Verb::Replay(_)) {
        // Like any filter: a closed pipe ends the process quietly. The
        // driver and replay keep Rust's default (SIGPIPE ignored, writes
        // fail and are dropped) so that they still park the platform and
        // close their recording.
        // SAFETY: setting a signal's disposition to the default has no
        // preconditions; no handler is installed.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
    let result = match cli.command {
        Verb::Run(a) => run::run(*a),
        Verb::Sim(a) => sim::run(a),
        Verb::Modes(a) => modes::print(a),
        Verb::Profiles(a) => listing::profiles(a),
        Verb::Bench(a) => launchsim_bench::run(a),
        Verb::Fire(a) => fire::run(a),
        Verb::SetIsolation(a) => isolation::run(a),
        Verb::Abort(a) => client::simple(bridges::wire::command_kind::ABORT, a),
        Verb::Reset(a) => client::simple(bridges::wire::command_kind::RESET, a),
        Verb::Engage(a) => client::simple(bridges::wire::command_kind::ENGAGE, a),
        Verb::Park(a) => client::simple(bridges::wire::command_kind::PARK, a),
        Verb::Estop(a) => client::simple(bridges::wire::command_kind::ESTOP, a),
        Verb::Platforms => listing::platforms(),
        Verb::CueingReport(a) => cueing_report::run(a),
        Verb::Sweep(a) => sweep::run(a),
        Verb::Echo(a) => echo::run(a),
        Verb::Events(a) => events::run(a),
        Verb::Resim(a) => resim::run(a),
        Verb::Recover(a) => recover::run(a),
        Verb::Index(a) => index::run(a),
        Verb::Inspect(a) => inspect::run(a),
        Verb::Replay(a) => replay::run(a),
        Verb::Pause(a) => client::simple(bridges::wire::command_kind::PAUSE, a),
        Verb::Resume(a) => client::simple(bridges::wire::command_kind::RESUME, a),
        Verb::Step(a) => client::simple(bridges::wire::command_kind::STEP, a),
        Verb::Console => console::run(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("launchsim: error: {e:#}");
            match e.downcast_ref::<client::ClientError>() {
                Some(c) => ExitCode::from(c.code),
                None => ExitCode::FAILURE,
            }
        }
    }
}
