//! `launchsim`: the command line. Wiring only: physics lives in
//! motion-profiles, the executive in rt-core, outputs in bridges/recordings.

/// Prints a line on stdout. A stdout that went away (`launchsim sim … |
/// head`) is no reason to panic: the line is dropped (the verbs that do not
/// drive anything also die quietly of the SIGPIPE, see `main`).
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod bench;
mod bench_bm21;
mod bench_bridges;
mod bench_cueing;
mod bench_record;
mod client;
mod cueing_report;
mod modes;
mod paced;
mod plot;
mod recording;
mod replay;
mod run;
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
    Run(run::PacedArgs),
    /// Run the same executive offline, as fast as the CPU allows.
    Sim(run::SimArgs),
    /// Print the linearised model's natural frequencies, damping and dominant coordinates.
    Modes(modes::ModesArgs),
    /// List the bundled profiles.
    Profiles,
    /// Benchmarks of the running executive.
    Bench(bench::BenchArgs),
    /// Fire a launch (or a program) on the running driver; exit 0 when acknowledged.
    Fire(client::FireArgs),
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
    /// Salvo study over a profile parameter: bounce angle at muzzle exit and rocket range per shot (BM-21).
    Sweep(sweep::SweepArgs),
    /// Offline launch through the cueing stage: vehicle vs platform motion per DOF, limit usage, margins, PNG plot.
    CueingReport(cueing_report::ReportArgs),
    /// Print live motion frames from the running driver (iceoryx2).
    Echo(client::EchoArgs),
    /// Print the running driver's events (iceoryx2), checking their sequence numbers.
    Events(client::EventsArgs),
    /// Re-simulate a recording offline and compare every frame bit for bit.
    Resim(recording::ResimArgs),
    /// Rewrite a recording without footer (a crashed run) as a valid, indexed file.
    Recover(recording::RecoverArgs),
    /// Summarise a recording: topics, launches with their peaks, loop statistics, drops.
    Inspect(recording::InspectArgs),
    /// Republish a recording on iceoryx2 and ROS 2, paced as recorded (or at --rate).
    Replay(replay::ReplayArgs),
    /// Pause a running replay.
    Pause(client::ClientArgs),
    /// Resume a paused replay.
    Resume(client::ClientArgs),
    /// Publish the next frame of a paused replay.
    Step(client::ClientArgs),
}

/// Prints bundled profiles as `name[ (default)]<TAB>description`.
fn list<E: std::fmt::Display>(
    bundled: &[(&str, &str)],
    default: &str,
    describe: impl Fn(&str, &str) -> Result<String, E>,
) {
    for (name, text) in bundled {
        let desc = describe(name, text).unwrap_or_else(|e| format!("(does not load: {e})"));
        let mark = if *name == default { " (default)" } else { "" };
        out!("{name}{mark}\t{desc}");
    }
}

fn main() -> ExitCode {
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
        Verb::Run(a) => paced::paced(a),
        Verb::Sim(a) => run::offline(a),
        Verb::Modes(a) => modes::print(a),
        Verb::Profiles => {
            list(
                motion_profiles::BUNDLED,
                motion_profiles::DEFAULT_PROFILE,
                |n, t| {
                    motion_profiles::profile::from_text(n, t).map(|p| match p.model {
                        motion_profiles::ModelProfile::Mfu(m) => m.description,
                        motion_profiles::ModelProfile::Bm21(m) => m.description,
                    })
                },
            );
            Ok(())
        }
        Verb::Bench(a) => bench::run(a),
        Verb::Fire(a) => client::fire(a),
        Verb::Abort(a) => client::simple(bridges::wire::command_kind::ABORT, a),
        Verb::Reset(a) => client::simple(bridges::wire::command_kind::RESET, a),
        Verb::Engage(a) => client::simple(bridges::wire::command_kind::ENGAGE, a),
        Verb::Park(a) => client::simple(bridges::wire::command_kind::PARK, a),
        Verb::Estop(a) => client::simple(bridges::wire::command_kind::ESTOP, a),
        Verb::Platforms => {
            list(
                motion_profiles::BUNDLED_PLATFORMS,
                motion_profiles::DEFAULT_PLATFORM,
                |n, _| motion_profiles::load_platform(n, 1_000_000).map(|p| p.description),
            );
            Ok(())
        }
        Verb::CueingReport(a) => cueing_report::run(a),
        Verb::Sweep(a) => sweep::run(a),
        Verb::Echo(a) => client::echo(a),
        Verb::Events(a) => client::events(a),
        Verb::Resim(a) => recording::resim(a),
        Verb::Recover(a) => recording::recover(a),
        Verb::Inspect(a) => recording::inspect(a),
        Verb::Replay(a) => replay::replay(a),
        Verb::Pause(a) => client::simple(bridges::wire::command_kind::PAUSE, a),
        Verb::Resume(a) => client::simple(bridges::wire::command_kind::RESUME, a),
        Verb::Step(a) => client::simple(bridges::wire::command_kind::STEP, a),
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
