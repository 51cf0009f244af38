//! `launchsim bench loop`: the paced loop's wake-up latency, measured the
//! way cyclictest measures the machine's timer latency, so that the two can
//! be compared side by side (bench/loop-vs-cyclictest.sh).

use anyhow::{Context, Result, bail};
use clap::Args;

use motion_profiles::ModelVisitor;
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::executive::{Executive, NullSink};
use rt_core::pacing::{self, OverrunPolicy};
use rt_core::time::{NS_PER_S, parse_duration_ns};
use rt_core::{LoopStats, Model};

use driver::RtArgs;

/// `launchsim bench loop`.
#[derive(Args, Clone, Debug)]
pub struct LoopArgs {
    /// Bundled profile name or path.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// How long to measure.
    #[arg(long, default_value = "20s")]
    pub duration: String,
    /// Tick rate.
    #[arg(long, default_value_t = 1000)]
    pub rate_hz: u64,
    /// Fire a launch this often, so that the measured ticks include launches.
    #[arg(long, default_value = "2s")]
    pub fire_every: String,
    /// Fires per launch: a burst of this many at once (the AGS-17's
    /// trigger held for N rounds; 1 for the other models). The executive's
    /// table holds 64 scheduled commands, and the AGS-17's box 29 rounds:
    /// `--burst 10 --fire-every 1.2s --duration 3.5s` measures two bursts.
    #[arg(long, default_value_t = 1)]
    pub burst: u32,
    /// Motion platform (engaged at the start): bundled name, path, `auto`
    /// (the profile's station) or `none`.
    #[arg(long, default_value = motion_profiles::platform::AUTO_PLATFORM)]
    pub platform: String,
    /// Real-time options of the loop thread.
    #[command(flatten)]
    pub rt: RtArgs,
}

struct Job {
    ticks: u64,
    burst: u32,
    fire_every_ticks: u64,
    rt: rt_core::rt_setup::RtConfig,
    cueing: Option<rt_core::cueing::Cueing>,
}

impl ModelVisitor for Job {
    type Output = Result<(LoopStats, rt_core::rt_setup::RtReport)>;

    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let events = Handoff::<Event>::new(1024);
        let (tx, rx) = command_queue(1024);
        let mut t = self.fire_every_ticks;
        let mut id = 0;
        while t < self.ticks && self.fire_every_ticks > 0 {
            for _ in 0..self.burst {
                id += 1;
                tx.send(Command {
                    kind: CommandKind::Fire,
                    when: When::AtTick(t),
                    id,
                })
                .context("scheduling launches")?;
            }
            t += self.fire_every_ticks;
        }
        let mut exec = Executive::new(model, self.ticks - 1, Some(rx), events);
        if let Some(c) = self.cueing {
            exec = exec.with_platform(c)?;
            tx.send(Command {
                kind: CommandKind::Engage,
                when: When::AtTick(0),
                id: 0,
            })
            .context("engage")?;
        }
        driver::signal::install_stop_signal();
        let rt = self.rt;
        let h = std::thread::Builder::new()
            .name("launchsim-loop".into())
            .stack_size(8 << 20)
            .spawn(move || {
                let r = pacing::run_paced(
                    &mut exec,
                    &mut NullSink,
                    OverrunPolicy::CatchUp { max_late: 10 },
                    &rt,
                    driver::signal::stop_flag(),
                );
                (exec.stats().clone(), r)
            })?;
        h.join()
            .map_err(|_| anyhow::anyhow!("loop thread panicked"))
    }
}

/// `launchsim bench loop`.
pub fn run(a: LoopArgs) -> Result<()> {
    if a.rate_hz == 0 || NS_PER_S % a.rate_hz != 0 {
        bail!(
            "--rate-hz {}: 1 s must divide into whole-ns ticks",
            a.rate_hz
        );
    }
    let dt_ns = NS_PER_S / a.rate_hz;
    let profile = motion_profiles::load(&a.profile)?;
    let ticks = parse_duration_ns(&a.duration).context("--duration")? / dt_ns;
    if ticks == 0 {
        bail!("--duration {}: shorter than one tick", a.duration);
    }
    let fire_every_ticks = parse_duration_ns(&a.fire_every).context("--fire-every")? / dt_ns;
    let cueing = match a.platform.as_str() {
        "none" => None,
        p => Some(driver::cueing(
            &motion_profiles::load_platform(profile.platform_named(p), dt_ns)?,
            dt_ns,
        )?),
    };
    let job = Job {
        ticks,
        burst: a.burst.max(1),
        fire_every_ticks,
        rt: a.rt.config(),
        cueing,
    };
    let (stats, report) = motion_profiles::build(&profile, dt_ns, job)??;
    if let Some(w) = report.warning() {
        eprintln!("launchsim: {w}");
    }
    out!("real-time: {}", report.granted.join(", "));
    out!("{stats}");
    out!("{}", stats.result_line());
    Ok(())
}
