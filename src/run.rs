//! Options of `launchsim run` and `launchsim sim`, the plan they share, the
//! collector of a run's report, and `sim` (offline: the same executive, the
//! same commands, a virtual clock). The paced run is in `paced.rs`.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use bridges::drain::Consumer;
use motion_profiles::{ModelVisitor, Profile};
use recordings::csv::CsvWriter;
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::cueing::Cueing;
use rt_core::executive::{Executive, RunLog};
use rt_core::model::RoundImpact;
use rt_core::rt_setup::RtConfig;
use rt_core::summary::Peaks;
use rt_core::time::{NS_PER_S, format_ns_as_s, parse_duration_ns, tick_at_or_after};
use rt_core::{LoopStats, Model, MotionFrame};

/// Options shared by `run` and `sim`.
#[derive(Args, Clone, Debug)]
pub struct CommonArgs {
    /// Bundled profile name or path to a profile TOML.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// How long to run (5s, 1500ms, ...).
    #[arg(long, default_value = "5s")]
    pub duration: String,
    /// Fire a launch at this sim time (repeatable).
    #[arg(long = "fire-at", value_name = "TIME")]
    pub fire_at: Vec<String>,
    /// Fire the profile's program NAME starting at TIME, at its laying (repeatable).
    #[arg(long = "program-at", value_name = "NAME@TIME")]
    pub program_at: Vec<String>,
    /// Do not fly the rounds to impact (exits are still reported).
    #[arg(long)]
    pub no_flights: bool,
    /// Tick rate, overriding the profile's dt_ns (must divide 1 s into whole ns).
    #[arg(long)]
    pub rate_hz: Option<u64>,
    /// Write every frame to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Motion platform: bundled name or path to a platform TOML.
    #[arg(long, default_value = motion_profiles::DEFAULT_PLATFORM)]
    pub platform: String,
    /// Engage the platform at this sim time (it starts parked).
    #[arg(long = "engage-at", value_name = "TIME")]
    pub engage_at: Vec<String>,
    /// Park the platform at this sim time.
    #[arg(long = "park-at", value_name = "TIME")]
    pub park_at: Vec<String>,
    /// E-stop the platform at this sim time.
    #[arg(long = "estop-at", value_name = "TIME")]
    pub estop_at: Vec<String>,
}

/// `launchsim sim`.
#[derive(Args, Clone, Debug)]
pub struct SimArgs {
    #[command(flatten)]
    pub common: CommonArgs,
}

/// What to do when ticks fall behind.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overrun {
    /// Run missed ticks back to back (at most --max-late in a row), then skip.
    CatchUp,
    /// Drop missed ticks; sim time stays locked to wall time.
    Skip,
}

/// Real-time options of the loop thread.
#[derive(Args, Clone, Debug)]
pub struct RtArgs {
    /// SCHED_FIFO priority of the loop thread (1-99).
    #[arg(long, default_value_t = 80, value_parser = clap::value_parser!(i32).range(1..=99))]
    pub rt_priority: i32,
    /// Pin the loop thread to this CPU (default: the last CPU).
    #[arg(long)]
    pub cpu: Option<usize>,
    /// Ask for no real-time measures at all (no SCHED_FIFO, mlockall, affinity).
    #[arg(long)]
    pub no_rt: bool,
}

impl RtArgs {
    pub fn config(&self) -> RtConfig {
        if self.no_rt {
            return RtConfig::none();
        }
        let last_cpu = std::thread::available_parallelism().map_or(0, |n| n.get() - 1);
        RtConfig {
            fifo_priority: Some(self.rt_priority),
            cpu: Some(self.cpu.unwrap_or(last_cpu)),
            ..RtConfig::default()
        }
    }
}

/// `launchsim run`.
#[derive(Args, Clone, Debug)]
pub struct PacedArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Overrun policy.
    #[arg(long, value_enum, default_value_t = Overrun::CatchUp)]
    pub overrun: Overrun,
    /// Late ticks run back to back before catch-up gives up and skips.
    #[arg(long, default_value_t = 10)]
    pub max_late: u32,
    #[command(flatten)]
    pub rt: RtArgs,
    #[command(flatten)]
    pub bridges: crate::paced::BridgeArgs,
}

/// A run, resolved from the command line.
pub struct Plan {
    pub profile: Profile,
    pub platform: motion_profiles::PlatformProfile,
    pub dt_ns: u64,
    pub ticks: u64,
    /// Commands from the command line (`--fire-at`, `--engage-at`, …), in
    /// tick order; ids 1, 2, … in this order.
    pub commands: Vec<(u64, CommandKind)>,
    /// Fly the rounds (not `--no-flights`).
    pub flights: bool,
}

pub fn plan(a: &CommonArgs) -> Result<Plan> {
    let profile = motion_profiles::load(&a.profile)?;
    let dt_ns = match a.rate_hz {
        None => profile.dt_ns(),
        Some(0) => bail!("--rate-hz 0: the rate must be positive"),
        Some(r) if NS_PER_S % r != 0 => {
            bail!(
                "--rate-hz {r}: 1 s is not a whole number of ns ticks at this rate (dt must be an integer)"
            )
        }
        Some(r) => NS_PER_S / r,
    };
    let (lo, hi) = (
        motion_profiles::profile::MIN_DT_NS,
        motion_profiles::profile::MAX_DT_NS,
    );
    if !(lo..=hi).contains(&dt_ns) {
        bail!("tick of {dt_ns} ns is outside [{lo}, {hi}] ns");
    }
    let duration_ns = parse_duration_ns(&a.duration).context("--duration")?;
    let ticks = tick_at_or_after(duration_ns, dt_ns);
    if ticks == 0 {
        bail!(
            "--duration {}: must be at least one tick ({dt_ns} ns)",
            a.duration
        );
    }
    let mut commands = Vec::new();
    for (flag, times, kind) in [
        ("--fire-at", &a.fire_at, CommandKind::Fire),
        ("--engage-at", &a.engage_at, CommandKind::Engage),
        ("--park-at", &a.park_at, CommandKind::Park),
        ("--estop-at", &a.estop_at, CommandKind::EStop),
    ] {
        for f in times {
            let t = parse_duration_ns(f).with_context(|| format!("{flag} {f}"))?;
            if t >= duration_ns {
                bail!(
                    "{flag} {f} is at or beyond the end of the run (--duration {})",
                    a.duration
                );
            }
            commands.push((tick_at_or_after(t, dt_ns), kind));
        }
    }
    for spec in &a.program_at {
        let (name, at) = spec
            .rsplit_once('@')
            .with_context(|| format!("--program-at {spec}: expected NAME@TIME"))?;
        let Some(p) = profile.programs.iter().find(|p| p.name == name) else {
            let known: Vec<&str> = profile.programs.iter().map(|p| p.name.as_str()).collect();
            bail!(
                "--program-at {spec}: the profile has no program '{name}' (it has: {})",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            );
        };
        let t0 = parse_duration_ns(at).with_context(|| format!("--program-at {spec}"))?;
        let kind = match p.laying {
            0 => CommandKind::Fire,
            l => CommandKind::FireLaid(l),
        };
        for o in &p.offsets_ns {
            let t = t0.saturating_add(*o);
            if t >= duration_ns {
                bail!(
                    "--program-at {spec}: its shot at {} is at or beyond the end of the run (--duration {})",
                    format_ns_as_s(t),
                    a.duration
                );
            }
            commands.push((tick_at_or_after(t, dt_ns), kind));
        }
    }
    commands.sort_by_key(|c| c.0);
    let platform = motion_profiles::load_platform(&a.platform, dt_ns)?;
    Ok(Plan {
        profile,
        platform,
        dt_ns,
        ticks,
        commands,
        flights: !a.no_flights,
    })
}

/// Collects what the drain thread sees.
pub struct Collector {
    pub peaks: Peaks,
    pub log: RunLog,
    pub csv: Option<CsvWriter<BufWriter<File>>>,
    pub csv_error: Option<std::io::Error>,
    pub notes: Vec<String>,
    pub dt_ns: u64,
    /// Rounds that left their tube, with their tick.
    pub rounds: Vec<(u64, rt_core::model::RoundExit)>,
}

impl Collector {
    pub fn new(csv: Option<&PathBuf>, dt_ns: u64) -> Result<Self> {
        let csv = match csv {
            None => None,
            Some(p) => Some(
                File::create(p)
                    .and_then(|f| CsvWriter::new(BufWriter::new(f)))
                    .with_context(|| format!("--csv {}", p.display()))?,
            ),
        };
        Ok(Self {
            peaks: Peaks::default(),
            log: RunLog::default(),
            csv,
            csv_error: None,
            notes: Vec::new(),
            dt_ns,
            rounds: Vec::new(),
        })
    }
}

impl Consumer for Collector {
    fn frame(&mut self, f: &MotionFrame) {
        self.peaks.note(f);
        if let (Some(w), None) = (self.csv.as_mut(), self.csv_error.as_ref())
            && let Err(e) = w.write(f)
        {
            self.csv_error = Some(e);
        }
    }

    fn event(&mut self, e: &Event) {
        self.log.note(e);
        let t = |tick: u64| format_ns_as_s(tick * self.dt_ns);
        match *e {
            // Scheduling is acknowledged to the sender; the report lists what happened.
            Event::Accepted { .. } => {}
            Event::Applied(s) => {
                self.notes
                    .push(format!("{} {} (tick {})", t(s.tick), s.kind, s.tick))
            }
            Event::Rejected {
                tick,
                command,
                reason,
            } => self.notes.push(format!(
                "{} rejected {} #{}: {reason}",
                t(tick),
                command.kind,
                command.id
            )),
            Event::Cancelled { tick, command } => self.notes.push(format!(
                "{} cancelled {} #{}",
                t(tick),
                command.kind,
                command.id
            )),
            Event::Fault { tick, kind } => self
                .notes
                .push(format!("{} FAULT {kind:?}: model reset to rest", t(tick))),
            Event::Dropped { first, count } => self.notes.push(format!(
                "{} dropped {count} tick(s) from tick {first}",
                t(first)
            )),
            Event::RoundExit { tick, exit } => {
                self.notes.push(format!(
                    "{} round {} left tube {} (tick {tick})",
                    t(tick),
                    exit.round,
                    exit.tube
                ));
                self.rounds.push((tick, exit));
            }
            Event::Parked { tick, report } => self.notes.push(format!(
                "{} platform parked: {} took {} (bound {})",
                t(tick),
                report.cause.name(),
                format_ns_as_s(report.ticks * self.dt_ns),
                format_ns_as_s(report.bound_ticks * self.dt_ns)
            )),
        }
    }
}

/// The impacts of a run's rounds: those the flight thread flew
/// (`flown`), or — offline, where there is none — the collector's rounds
/// flown now with the profile's flight model.
fn print_impacts(plan: &Plan, c: &Collector, flown: Option<&[(u64, RoundImpact)]>) {
    let computed: Vec<(u64, RoundImpact)>;
    let fly = motion_profiles::flight_of(&plan.profile).filter(|_| plan.flights);
    let impacts = match (flown, fly) {
        (Some(f), _) => f,
        (None, Some(fly)) => {
            computed = c.rounds.iter().map(|(t, e)| (*t, fly(e))).collect();
            &computed
        }
        (None, None) => return,
    };
    if c.rounds.is_empty() && impacts.is_empty() {
        return;
    }
    out!(
        "rounds ({} left their tubes, {} flown; deviation + = right of the aim):",
        c.rounds.len(),
        impacts.len()
    );
    out!("  round tube   exit [s]  elev [°]  trav [°]  range [m]  deviation [m]  flight [s]");
    for (tick, i) in impacts {
        let e = &i.exit;
        out!(
            "  {:>5} {:>4} {:>10.4} {:>9.3} {:>9.3} {:>10.1} {:>14.2} {:>11.2}",
            e.round,
            e.tube,
            (tick * plan.dt_ns + e.offset_ns) as f64 * 1e-9,
            e.elevation_rad.to_degrees(),
            e.traverse_rad.to_degrees(),
            i.range_m,
            i.deviation_m,
            i.time_of_flight_s
        );
    }
}

pub(crate) fn finish_report(
    plan: &Plan,
    mut c: Collector,
    stats: &LoopStats,
    flown: Option<&[(u64, RoundImpact)]>,
) -> Result<()> {
    out!(
        "profile {} (model {}), dt {} ns, {} ticks ({})",
        plan.profile.source,
        plan.profile.model_name(),
        plan.dt_ns,
        plan.ticks,
        format_ns_as_s(plan.ticks * plan.dt_ns)
    );
    out!("events:");
    if c.notes.is_empty() {
        out!("  (none)");
    }
    for n in &c.notes {
        out!("  {n}");
    }
    print_impacts(plan, &c, flown);
    print!("{}", c.peaks);
    out!("loop:");
    for line in stats.to_string().lines() {
        out!("  {line}");
    }
    if let Some(e) = c.csv_error.take() {
        bail!("writing CSV: {e}");
    }
    if let Some(w) = c.csv.take() {
        w.finish().context("flushing CSV")?;
    }
    Ok(())
}

pub(crate) static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
}

/// SIGINT and SIGTERM end a paced run cleanly at the next tick.
pub fn install_stop_signal() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// Set by SIGINT/SIGTERM.
pub fn stop_flag() -> &'static AtomicBool {
    &STOP
}

/// Queues the command-line commands, with ids 1, 2, … in plan order.
pub(crate) fn schedule_commands(
    tx: &rt_core::CommandSender,
    commands: &[(u64, CommandKind)],
) -> Result<()> {
    for (i, &(t, kind)) in commands.iter().enumerate() {
        tx.send(Command {
            kind,
            when: When::AtTick(t),
            id: i as u64 + 1,
        })
        .with_context(|| {
            format!(
                "scheduling command-line command {} ({kind} at tick {t}): more than the queue holds",
                i + 1
            )
        })?;
    }
    Ok(())
}

/// The cueing stage of a plan's platform for ticks of `dt_ns`.
pub(crate) fn cueing(platform: &motion_profiles::PlatformProfile, dt_ns: u64) -> Result<Cueing> {
    Cueing::new(platform.config.clone(), dt_ns)
        .map_err(|e| anyhow::anyhow!("{}: `{}`: {}", platform.source, e.key, e.message))
}

struct OfflineJob {
    plan_ticks: u64,
    commands: Vec<(u64, CommandKind)>,
    cueing: Cueing,
    collector: Collector,
}

impl ModelVisitor for OfflineJob {
    type Output = Result<(LoopStats, Collector)>;

    fn visit<M: Model + 'static>(mut self, model: M) -> Self::Output {
        let events = Handoff::<Event>::new(4096);
        let (tx, rx) = command_queue(256);
        schedule_commands(&tx, &self.commands)?;
        let mut exec = Executive::new(model, self.plan_ticks - 1, Some(rx), events.clone())
            .with_platform(self.cueing)?;
        // Offline there is no loop thread to protect: the sink hands each
        // frame straight to the collector, after the events of its tick.
        struct Direct<'a> {
            collector: &'a mut Collector,
            events: &'a Handoff<Event>,
        }
        impl rt_core::FrameSink for Direct<'_> {
            fn publish(&mut self, f: &MotionFrame) -> bool {
                while let Some(e) = self.events.pop() {
                    self.collector.event(&e);
                }
                self.collector.frame(f);
                true
            }
        }
        exec.run_offline(
            0,
            &mut Direct {
                collector: &mut self.collector,
                events: &events,
            },
        );
        while let Some(e) = events.pop() {
            self.collector.event(&e);
        }
        Ok((exec.stats().clone(), self.collector))
    }
}

pub fn offline(a: SimArgs) -> Result<()> {
    let plan = plan(&a.common)?;
    let job = OfflineJob {
        plan_ticks: plan.ticks,
        commands: plan.commands.clone(),
        cueing: cueing(&plan.platform, plan.dt_ns)?,
        collector: Collector::new(a.common.csv.as_ref(), plan.dt_ns)?,
    };
    let (stats, collector) = motion_profiles::build(&plan.profile, plan.dt_ns, job)??;
    finish_report(&plan, collector, &stats, None)
}
