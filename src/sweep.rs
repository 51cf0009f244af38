//! `launchsim sweep`: a parameter sweep over the profile model's declared
//! study (studies::sweep): a table on stdout, `DIR/sweep.csv`, the figure
//! `DIR/sweep.{png,svg}`, progress on stderr when it is a terminal.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use studies::{StudyOptions, declared};

/// `launchsim sweep`.
#[derive(Args, Clone, Debug)]
pub struct SweepArgs {
    /// Bundled profile name or path (its model's study is run).
    #[arg(long, default_value = "bm21")]
    pub profile: String,
    /// KEY=START:STOP:STEP (inclusive) or KEY=V1,V2,… — any numeric key of
    /// the profile (or a named choice such as launch.shape), e.g.
    /// salvo.delay_s=0.40:0.60:0.02 or attack_angle_deg=30:60:5.
    #[arg(long)]
    pub param: String,
    /// KEY=VALUE set in every case before the sweep (repeatable), e.g.
    /// isolation.mode=active while the WW-4's gains are swept.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Rounds per salvo (bm21; default 5).
    #[arg(long)]
    pub shots: Option<usize>,
    /// Directory for sweep.csv and sweep.{png,svg} (created).
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Skip the rocket flights (bm21: bounce angles only).
    #[arg(long)]
    pub no_flight: bool,
}

pub fn run(a: SweepArgs) -> Result<()> {
    let mut profile = motion_profiles::load(&a.profile)?;
    for spec in &a.set {
        profile = studies::sweep::with_set(&profile, spec)?;
    }
    let param = studies::sweep::parse(&a.param, &profile)?;
    let study = declared(
        &profile,
        &StudyOptions {
            shots: a.shots,
            flights: !a.no_flight,
        },
    )?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = crate::progress::bar("sweep", "cases");
    let started = std::time::Instant::now();
    let cases = studies::sweep::run(
        &profile,
        study.as_ref(),
        &param,
        jobs,
        &crate::progress::callback(&bar),
    );
    bar.finish_and_clear();
    let cases = cases?;
    eprintln!(
        "sweep: {}/{} cases of {} in {:.2} s on {} thread(s)",
        cases.len(),
        param.values.len(),
        study.describe(),
        started.elapsed().as_secs_f64(),
        jobs.clamp(1, param.values.len())
    );
    print!("{}", study.table(&param.key, &cases));
    let o = studies::sweep::write(&a.out, study.as_ref(), &param, &a.param, &cases)?;
    out!(
        "wrote {}, {} and {}",
        o.csv.display(),
        o.figure.png.display(),
        o.figure.svg.display()
    );
    Ok(())
}
