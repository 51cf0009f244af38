//! The outputs to platform controllers of a paced run (issue 18,
//! `stations::outputs`): the platform profile's `[output.NAME]` tables and
//! the command line's `--output`s, checked before the loop starts (an
//! error names the key), one thread each with its own frame handoff, and
//! their lines in the summary.

use std::sync::Arc;

use bridges::control::{ControlPortsSpec, OverflowCounter, overflow_counter};
use motion_profiles::output::OutputDecl;
use rt_core::command::{CommandSender, Handoff};
use rt_core::cueing::{MAX_OUTPUTS, PlatformConfig};
use rt_core::frame::MotionFrame;
use stations::outputs::spec::OutputSpec;
use stations::outputs::thread::{self, OutputReport, OutputStart, OutputThread};

use crate::error::{Error, Result, invalid};

/// The run's outputs: the profile's first (by name), then the command
/// line's in order (`--output 1`, …), checked for a loop of `dt_ns`.
pub fn specs(
    profile: &motion_profiles::output::OutputSection,
    cli: &[OutputDecl],
    dt_ns: u64,
) -> Result<Vec<OutputSpec>> {
    let loop_hz = 1e9 / dt_ns as f64;
    let mut v = Vec::new();
    for (name, d) in profile {
        v.push(
            OutputSpec::build(name, &format!("output.{name}"), d, loop_hz)
                .map_err(|e| Error::Invalid(format!("platform profile: {e}")))?,
        );
    }
    for (i, d) in cli.iter().enumerate() {
        let origin = format!("--output {}", i + 1);
        v.push(
            OutputSpec::build(&origin, &origin, d, loop_hz)
                .map_err(|e| Error::Invalid(e.to_string()))?,
        );
    }
    if v.len() > MAX_OUTPUTS {
        invalid!("{} outputs: at most {MAX_OUTPUTS}", v.len());
    }
    Ok(v)
}

/// Starts every output; a link that cannot be opened (a port in use, a
/// serial device missing) stops the run before its loop, naming the key.
#[allow(clippy::too_many_arguments)] // the run's ports, passed once
pub fn start(
    specs: Vec<OutputSpec>,
    dt_s: f64,
    platform: &PlatformConfig,
    commands: &CommandSender,
    handoffs: &mut Vec<Arc<Handoff<MotionFrame>>>,
    counters: &mut Vec<OverflowCounter>,
    spec: &mut ControlPortsSpec,
    say: &dyn Fn(&str),
) -> Result<Vec<OutputThread>> {
    let mut threads = Vec::new();
    for (i, s) in specs.into_iter().enumerate() {
        let line = format!(
            "output {} ({}): {} to {} at {} Hz",
            i + 1,
            s.name,
            s.kind(),
            s.transport,
            s.rate_hz
        );
        let start = OutputStart {
            dt_s,
            geometry: platform.geometry.clone(),
            index: i as u8,
            commands: commands.clone(),
            stroke_m: (
                platform.actuators.min_length_m,
                platform.actuators.max_length_m,
            ),
            ranges: std::array::from_fn(|k| (platform.dof[k].min, platform.dof[k].max)),
            spec: s,
        };
        match thread::spawn(start) {
            Ok((t, frames, board)) => {
                // One name per output (at most MAX_OUTPUTS per run, once).
                let label: &'static str =
                    Box::leak(format!("frames not taken by output {}", i + 1).into_boxed_str());
                counters.push(overflow_counter(label, &frames));
                handoffs.push(frames);
                spec.outputs.push(board);
                threads.push(t);
                say(&line);
            }
            Err(e) => {
                for t in threads {
                    let _ = t.finish();
                }
                invalid!("{e}");
            }
        }
    }
    Ok(threads)
}

/// Waits until every output's controller is ready (a scripted engage at the
/// loop's first ticks would otherwise be refused while a Moog still
/// answers "waiting"), at most `timeout`, polling its board; a stop signal
/// ends the wait. `Err` names the first output not ready and why.
pub fn wait_ready(
    boards: &[Arc<bridges::diag::OutputBoard>],
    timeout: std::time::Duration,
    say: &dyn Fn(&str),
) -> Result<()> {
    let t0 = std::time::Instant::now();
    let not_ready = || boards.iter().map(|b| b.get()).find(|s| s.health != "ready");
    if not_ready().is_none() {
        return Ok(());
    }
    say(&format!(
        "waiting for the outputs' controllers to be ready before the loop starts (a scripted engage; at most {:.1} s, --wait-outputs)",
        timeout.as_secs_f64()
    ));
    loop {
        let Some(s) = not_ready() else {
            say(&format!(
                "outputs ready after {:.1} s: starting",
                t0.elapsed().as_secs_f64()
            ));
            return Ok(());
        };
        if crate::signal::stopped() {
            invalid!(
                "stopped by signal while waiting for output {} ({}) to be ready",
                s.number,
                s.what
            );
        }
        if t0.elapsed() >= timeout {
            invalid!(
                "output {} ({}) not ready after {:.1} s: {} ({}); the loop did not start (--wait-outputs 0s starts at once, the engage then refused)",
                s.number,
                s.what,
                timeout.as_secs_f64(),
                s.health,
                s.message
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Stops the outputs after the loop (each parks its controller first).
pub fn finish(threads: Vec<OutputThread>) -> Result<Vec<OutputReport>> {
    let mut v = Vec::new();
    let mut panicked = false;
    for t in threads {
        match t.finish() {
            Ok(r) => v.push(r),
            Err(_) => panicked = true,
        }
    }
    if panicked {
        return Err(Error::Panicked("output"));
    }
    Ok(v)
}

/// The summary's line of one output.
pub fn line(r: &OutputReport) -> String {
    let changes: Vec<String> = r
        .changes
        .iter()
        .map(|(h, c)| format!("{} ({})", h.name(), c.text()))
        .collect();
    format!(
        "output {}: {} packets ({} after the loop), {} send failures, {} samples (at most {} at once; {} frames lost, {} not finite), answers {} valid / {} malformed, {} fault(s), {} health reports retried (queue full), controller {}{}; health: {}",
        r.name,
        r.sent,
        r.sent_after_loop,
        r.send_failures,
        r.samples,
        r.max_batch,
        r.frames_lost,
        r.not_finite,
        r.answers.0,
        r.answers.1,
        r.faults,
        r.reports_retried,
        if r.never_answered {
            "never answered"
        } else if r.settled {
            "down"
        } else {
            "NOT down"
        },
        if r.never_answered { "" } else { " at the end" },
        changes.join(" → ")
    )
}
