//! `launchsim bench recorder`: the recorder's sustained rate. Frames of an
//! offline MFU run with launches (so that compression sees real data) are
//! pushed into the recorder's handoff as fast as it takes them; the rate is
//! messages (seven per frame) and bytes written per second of wall time, next
//! to what a 1 kHz run needs.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Args;

use motion_profiles::ModelVisitor;
use recordings::recorder::{self, RecorderConfig, RecorderPorts};
use rt_core::command::{Command, CommandKind, Handoff, When, command_queue};
use rt_core::{Executive, Model, MotionFrame};

/// `launchsim bench recorder`.
#[derive(Args, Clone, Debug)]
pub struct RecorderBenchArgs {
    /// Frames to record (at 1 kHz: 60 000 = one minute of a run).
    #[arg(long, default_value_t = 60_000)]
    pub frames: u64,
    /// Where to write the file (deleted afterwards).
    #[arg(long, default_value = "/tmp")]
    pub dir: std::path::PathBuf,
}

struct Frames(u64);

impl ModelVisitor for Frames {
    type Output = Vec<MotionFrame>;
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let (tx, rx) = command_queue(4096);
        let mut t = 500;
        while t < self.0 {
            let _ = tx.send(Command {
                kind: CommandKind::Fire,
                when: When::AtTick(t),
                id: t,
            });
            t += 5000;
        }
        let mut exec = Executive::new(model, self.0 - 1, Some(rx), Handoff::new(8192));
        let mut out = Vec::with_capacity(self.0 as usize);
        exec.run_offline(1_797_000_000_000_000_000, &mut out);
        out
    }
}

/// Runs the benchmark.
pub fn run(a: RecorderBenchArgs) -> Result<()> {
    let profile = motion_profiles::load(motion_profiles::DEFAULT_PROFILE)?;
    let frames = motion_profiles::build(&profile, 1_000_000, Frames(a.frames.max(1)))?;
    let path = a
        .dir
        .join(format!("launchsim-bench-{}.mcap", std::process::id()));
    let ports = RecorderPorts {
        health: Default::default(),
        frames: Handoff::new(16_384),
        events: Handoff::new(16),
        diagnostics: Handoff::new(4),
        events_through: None,
    };
    let frames_in = ports.frames.clone();
    let rec = recorder::spawn(
        RecorderConfig {
            path: path.clone(),
            namespace: "/launchsim".into(),
            frame_prefix: "launchsim_".into(),
            metadata: BTreeMap::new(),
            profile_text: profile.text.clone(),
            platform_text: None,
            flush_every: Duration::from_millis(80),
            split_every_ticks: None,
            indexer: None,
        },
        ports,
    )
    .context("starting the recorder")?;
    let t0 = Instant::now();
    for f in &frames {
        while !frames_in.push(*f) {
            std::thread::yield_now();
        }
    }
    let report = rec
        .finish(BTreeMap::new())
        .map_err(|_| anyhow::anyhow!("recorder thread panicked"))?;
    let secs = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_file(&path);
    // Overflows here are the bench's own retries (it waits for room), not losses.
    let need_msgs = 7.0 * 1000.0;
    let mb_per_min = report.bytes as f64 / 1e6 * 60_000.0 / a.frames as f64;
    out!(
        "RESULT recorder frames={} messages={} seconds={secs:.3} msgs_per_s={:.0} mb_per_s={:.2} x_1khz={:.1} file_mb_per_min_1khz={mb_per_min:.2} cpu_s={:.3}",
        report.frames,
        report.messages,
        report.messages as f64 / secs,
        report.bytes as f64 / 1e6 / secs,
        report.messages as f64 / secs / need_msgs,
        report.cpu_ns as f64 / 1e9
    );
    Ok(())
}
