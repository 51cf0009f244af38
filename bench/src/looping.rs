//! `launchsim bench loop`: the paced loop's wake-up latency, measured the
//! way cyclictest measures the machine's timer latency, so that the two can
//! be compared side by side (bench/loop-vs-cyclictest.sh).

use anyhow::{Context, Result, bail};
use clap::Args;

use motion_profiles::ModelVisitor;
use rt_core::command::{Command, CommandKind, CommandSender, Event, Handoff, When, command_queue};
use rt_core::executive::{Executive, NullSink};
use rt_core::pacing::{self, OverrunPolicy};
use rt_core::time::{NS_PER_S, parse_duration_ns};
use rt_core::{LoopStats, Model};

use driver::RtArgs;

/// What a loop bench runs: the profile, for how long, which launches,
/// on which platform (`bench loop` and `bench tick`).
#[derive(Args, Clone, Debug)]
pub struct LaunchArgs {
    /// Bundled profile name or path.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// How long to measure (sim time).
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
    /// Motion platform (engaged at the start): bundled name, path or
    /// `auto` (the profile's station), as `run` and `sim` take it.
    #[arg(long, default_value = motion_profiles::platform::AUTO_PLATFORM)]
    pub platform: String,
    /// Measure the loop without the cueing stage (a benchmark's baseline:
    /// every run of `run` and `sim` drives a platform, parked unless
    /// engaged).
    #[arg(long, conflicts_with = "platform")]
    pub no_platform: bool,
}

/// `launchsim bench loop`.
#[derive(Args, Clone, Debug)]
pub struct LoopArgs {
    /// What to run.
    #[command(flatten)]
    pub launches: LaunchArgs,
    /// Real-time options of the loop thread.
    #[command(flatten)]
    pub rt: RtArgs,
    /// Paced runs of the same launches, one after another. Prints each
    /// run's line, then the percentiles of all their ticks as one sample:
    /// one 3.5-s run's p99 is its 35 worst ticks, and one burst of the
    /// host's other work can make those.
    #[arg(long, default_value_t = 1)]
    pub reps: usize,
}

struct Job {
    launches: Launches,
    rt: rt_core::rt_setup::RtConfig,
    cueing: Option<rt_core::cueing::Cueing>,
}

/// The launches a loop bench schedules: a burst of `burst` fires every
/// `fire_every_ticks` over `ticks` ticks.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Launches {
    pub ticks: u64,
    pub burst: u32,
    pub fire_every_ticks: u64,
}

/// An executive for `model` with `launches` scheduled and the platform
/// (if any) engaged at tick 0; the sender must outlive the run.
pub(crate) fn executive<M: Model>(
    model: M,
    launches: Launches,
    cueing: Option<rt_core::cueing::Cueing>,
) -> Result<(Executive<M>, CommandSender)> {
    let events = Handoff::<Event>::new(1024);
    let (tx, rx) = command_queue(1024);
    let mut t = launches.fire_every_ticks;
    let mut id = 0;
    while t < launches.ticks && launches.fire_every_ticks > 0 {
        for _ in 0..launches.burst {
            id += 1;
            tx.send(Command {
                kind: CommandKind::Fire,
                when: When::AtTick(t),
                id,
            })
            .context("scheduling launches")?;
        }
        t += launches.fire_every_ticks;
    }
    let mut exec = Executive::new(model, launches.ticks - 1, Some(rx), events);
    if let Some(c) = cueing {
        exec = exec.with_platform(c)?;
        tx.send(Command {
            kind: CommandKind::Engage,
            when: When::AtTick(0),
            id: 0,
        })
        .context("engage")?;
    }
    Ok((exec, tx))
}

impl ModelVisitor for Job {
    type Output = Result<(LoopStats, rt_core::rt_setup::RtReport)>;

    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let (mut exec, tx) = executive(model, self.launches, self.cueing)?;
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
        let r = h
            .join()
            .map_err(|_| anyhow::anyhow!("loop thread panicked"));
        drop(tx);
        r
    }
}

/// The profile, the launches and the platform a loop bench's arguments name.
pub(crate) fn setup(
    a: &LaunchArgs,
) -> Result<(
    motion_profiles::Profile,
    Launches,
    Option<rt_core::cueing::Cueing>,
    u64,
)> {
    let LaunchArgs {
        profile,
        duration,
        rate_hz,
        fire_every,
        burst,
        platform,
        no_platform,
    } = a;
    let (rate_hz, burst) = (*rate_hz, *burst);
    if rate_hz == 0 || NS_PER_S % rate_hz != 0 {
        bail!("--rate-hz {rate_hz}: 1 s must divide into whole-ns ticks");
    }
    let dt_ns = NS_PER_S / rate_hz;
    let profile = motion_profiles::load(profile)?;
    let ticks = parse_duration_ns(duration).context("--duration")? / dt_ns;
    if ticks == 0 {
        bail!("--duration {duration}: shorter than one tick");
    }
    let fire_every_ticks = parse_duration_ns(fire_every).context("--fire-every")? / dt_ns;
    let cueing = match no_platform {
        true => None,
        false => Some(driver::cueing(
            &motion_profiles::load_platform(profile.platform_named(platform), dt_ns)?,
            dt_ns,
        )?),
    };
    let launches = Launches {
        ticks,
        burst: burst.max(1),
        fire_every_ticks,
    };
    Ok((profile, launches, cueing, dt_ns))
}

/// `p50/p99` of a histogram, µs, for a run's line.
fn p50_p99(h: &rt_core::stats::Histogram) -> String {
    let [a, b] = h.quantiles([0.5, 0.99]);
    format!("p50={:.1}µs p99={:.1}µs", a as f64 / 1e3, b as f64 / 1e3)
}

/// `launchsim bench loop`.
pub fn run(a: LoopArgs) -> Result<()> {
    anyhow::ensure!(a.reps >= 1, "--reps 0: at least one run");
    let (profile, launches, cueing, dt_ns) = setup(&a.launches)?;
    let rt = a.rt.config(dt_ns)?;
    let mut pooled = LoopStats::default();
    let mut granted = String::new();
    let mut warned: Option<String> = None;
    let mut runs = 0;
    for k in 1..=a.reps {
        let job = Job {
            launches,
            rt: rt.clone(),
            cueing: cueing.clone(),
        };
        let (stats, report) = motion_profiles::build(&profile, dt_ns, job)??;
        let w = report.warning();
        if w.is_some() && w != warned {
            eprintln!("launchsim: run {k}: {}", w.as_deref().unwrap_or_default());
            warned = w;
        }
        if k == 1 {
            granted = report.granted.join(", ");
        }
        runs = k;
        if a.reps > 1 {
            out!(
                "run {k}/{}: wake-up {}  tick compute {} p99.9={:.1}µs  late {} overruns {}",
                a.reps,
                p50_p99(&stats.wake_latency_ns),
                p50_p99(&stats.compute_ns),
                stats.compute_ns.quantile(0.999) as f64 / 1e3,
                stats.late,
                stats.overruns
            );
        }
        pooled.merge(&stats);
        if driver::signal::stopped() {
            break;
        }
    }
    out!("real-time: {granted}");
    if driver::signal::stopped() {
        out!(
            "stopped by a signal in run {runs} of {}: that run is cut short",
            a.reps
        );
    }
    if a.reps > 1 {
        out!("all runs' ticks as one sample:");
    }
    out!("{pooled}");
    out!("{}", pooled.result_line());
    out!("{}", pooled.compute_result_line());
    Ok(())
}
