//! `launchsim run` (paced) and `launchsim sim` (offline): the same executive,
//! the same commands, a different clock.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use std::sync::Arc;

use bridges::control::{self, ControlPortsSpec, ControlReport, OverflowCounter};
use bridges::drain::{self, Consumer};
use bridges::fanout::LoopSink;
use bridges::intake::{Intake, IntakeConfig, NamedProgram};
use bridges::iox::{self, COMMAND_SERVICE, EVENT_SERVICE, MOTION_SERVICE, MotionPublisher};
use bridges::ros::{self, RosConfig, RosPorts, RosStats};
use motion_profiles::{ModelVisitor, Profile};
use recordings::csv::CsvWriter;
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::executive::{Executive, RunLog};
use rt_core::pacing::{self, OverrunPolicy};
use rt_core::rt_setup::RtConfig;
use rt_core::summary::Peaks;
use rt_core::time::{NS_PER_S, format_ns_as_s, parse_duration_ns, tick_at_or_after};
use rt_core::{LiveStats, LoopStats, Model, MotionFrame};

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
    /// Tick rate, overriding the profile's dt_ns (must divide 1 s into whole ns).
    #[arg(long)]
    pub rate_hz: Option<u64>,
    /// Write every frame to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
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
    pub bridges: BridgeArgs,
}

/// A run, resolved from the command line.
pub struct Plan {
    pub profile: Profile,
    pub dt_ns: u64,
    pub ticks: u64,
    pub fire_ticks: Vec<u64>,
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
    let mut fire_ticks = Vec::new();
    for f in &a.fire_at {
        let t = parse_duration_ns(f).with_context(|| format!("--fire-at {f}"))?;
        if t >= duration_ns {
            bail!(
                "--fire-at {f} is at or beyond the end of the run (--duration {})",
                a.duration
            );
        }
        fire_ticks.push(tick_at_or_after(t, dt_ns));
    }
    Ok(Plan {
        profile,
        dt_ns,
        ticks,
        fire_ticks,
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
        }
    }
}

fn finish_report(plan: &Plan, mut c: Collector, stats: &LoopStats) -> Result<()> {
    println!(
        "profile {} (model {}), dt {} ns, {} ticks ({})",
        plan.profile.source,
        plan.profile.model_name(),
        plan.dt_ns,
        plan.ticks,
        format_ns_as_s(plan.ticks * plan.dt_ns)
    );
    println!("events:");
    if c.notes.is_empty() {
        println!("  (none)");
    }
    for n in &c.notes {
        println!("  {n}");
    }
    print!("{}", c.peaks);
    println!("loop:");
    for line in stats.to_string().lines() {
        println!("  {line}");
    }
    if let Some(e) = c.csv_error.take() {
        bail!("writing CSV: {e}");
    }
    if let Some(w) = c.csv.take() {
        w.finish().context("flushing CSV")?;
    }
    Ok(())
}

static STOP: AtomicBool = AtomicBool::new(false);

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

/// Queues one fire per `--fire-at` tick, with ids 1, 2, … in command-line order.
fn schedule_fires(tx: &rt_core::CommandSender, ticks: &[u64]) -> Result<()> {
    for (i, &t) in ticks.iter().enumerate() {
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::AtTick(t),
            id: i as u64 + 1,
        })
        .context("scheduling --fire-at")?;
    }
    Ok(())
}

/// Transports of `launchsim run`.
#[derive(Args, Clone, Debug)]
pub struct BridgeArgs {
    /// Do not publish on ROS 2 (no DDS participant is created).
    #[arg(long)]
    pub no_ros: bool,
    /// Do not publish on iceoryx2 nor take commands from it.
    #[arg(long)]
    pub no_iceoryx: bool,
    /// ROS 2 node name.
    #[arg(long, default_value = "launchsim")]
    pub ros_node_name: String,
    /// ROS 2 namespace (`/` or `/a/b`).
    #[arg(long, default_value = "/")]
    pub ros_namespace: String,
    /// ROS 2 domain id (default: ROS_DOMAIN_ID, else 0).
    #[arg(long)]
    pub ros_domain_id: Option<u16>,
    /// Publish every n-th tick on the per-tick ROS 2 topics.
    #[arg(long, default_value_t = 1)]
    pub ros_decimation: u32,
    /// Prefix of the ROS 2 frame ids (`vehicle`, `truck_body`, `launcher`).
    #[arg(long, default_value = "launchsim_")]
    pub frame_prefix: String,
}

impl BridgeArgs {
    fn ros_config(&self) -> Result<Option<RosConfig>> {
        if self.no_ros {
            return Ok(None);
        }
        let domain_id = match self.ros_domain_id {
            Some(d) => d,
            None => ros::domain_id_from_env()?,
        };
        Ok(Some(RosConfig {
            node_name: self.ros_node_name.clone(),
            namespace: self.ros_namespace.clone(),
            domain_id,
            decimation: self.ros_decimation,
            localhost_only: ros::localhost_only_from_env(),
            frame_prefix: self.frame_prefix.clone(),
        }))
    }
}

struct PacedJob {
    plan_ticks: u64,
    fire_ticks: Vec<u64>,
    policy: OverrunPolicy,
    rt: RtConfig,
    collector: Collector,
    iceoryx: bool,
    ros: Option<RosConfig>,
    intake: IntakeConfig,
}

/// What a paced run reports besides the loop statistics.
struct BridgeReport {
    control: ControlReport,
    ros: Option<RosStats>,
    iox_send_failures: u64,
    iox_notify_failures: u64,
    iceoryx: bool,
}

fn handoff_counter<T: Send + 'static>(name: &'static str, h: &Arc<Handoff<T>>) -> OverflowCounter {
    let h = h.clone();
    (name, Arc::new(move || h.overflows()))
}

type LoopResult<M> = Option<(Executive<M>, rt_core::rt_setup::RtReport, (u64, u64))>;

impl ModelVisitor for PacedJob {
    type Output = Result<(LoopStats, Collector, BridgeReport)>;

    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let dt_ns = model.dt_ns();
        let exec_events = Handoff::<Event>::new(4096);
        let collector_events = Handoff::<Event>::new(8192);
        let collector_frames = Handoff::<MotionFrame>::new(8192);
        let live = Handoff::<LiveStats>::new(4);
        let (tx, rx) = command_queue(256);
        schedule_fires(&tx, &self.fire_ticks)?;
        let mut exec = Executive::new(model, self.plan_ticks - 1, Some(rx), exec_events.clone());
        exec.set_live_stats(live.clone(), (NS_PER_S / dt_ns).max(1));
        let mut intake_cfg = self.intake;
        intake_cfg.first_id = self.fire_ticks.len() as u64 + 1;
        let intake = Intake::new(intake_cfg, tx, exec.progress());

        let mut handoffs = vec![collector_frames.clone()];
        let mut counters = vec![
            handoff_counter("collector frame overflows", &collector_frames),
            handoff_counter("loop event handoff overflows", &exec_events),
        ];
        let mut spec = ControlPortsSpec {
            exec_events: exec_events.clone(),
            live: live.clone(),
            collector_events: collector_events.clone(),
            ros_commands: None,
            ros_events: None,
            ros_diagnostics: None,
            counters: Vec::new(),
            iceoryx: self.iceoryx,
        };
        let ros_bridge = match self.ros {
            None => None,
            Some(cfg) => {
                // 8 s of frames at 1 kHz: DDS may stall that long before frames are lost.
                let frames = Handoff::<MotionFrame>::new(8192);
                let ports = RosPorts {
                    frames: frames.clone(),
                    events: Handoff::new(8192),
                    diagnostics: Handoff::new(4),
                    commands: Handoff::new(1024),
                };
                counters.push(handoff_counter("ROS frame overflows", &frames));
                counters.push(handoff_counter("ROS command overflows", &ports.commands));
                spec.ros_commands = Some(ports.commands.clone());
                spec.ros_events = Some(ports.events.clone());
                spec.ros_diagnostics = Some(ports.diagnostics.clone());
                handoffs.push(frames);
                let desc = format!(
                    "ROS 2 node {}/{} (domain {}{})",
                    cfg.namespace.trim_end_matches('/'),
                    cfg.node_name,
                    cfg.domain_id,
                    if cfg.localhost_only {
                        ", localhost only"
                    } else {
                        ""
                    }
                );
                let b = ros::spawn(cfg, ports)?;
                println!("publishing on {desc}");
                Some(b)
            }
        };
        spec.counters = counters;
        let control = control::spawn(intake, spec)?;
        let drain = drain::spawn(
            collector_frames,
            collector_events,
            self.collector,
            Duration::from_millis(10),
        )?;
        install_stop_signal();
        let policy = self.policy;
        let rt = self.rt;
        let iceoryx = self.iceoryx;
        let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), String>>();
        let loop_thread = std::thread::Builder::new()
            .name("launchsim-loop".into())
            .stack_size(8 << 20)
            .spawn(move || -> LoopResult<M> {
                // The publisher is created on the loop thread (iceoryx2 ports stay on their thread).
                let (node, publisher) = if iceoryx {
                    match iox::node("launchsim-loop")
                        .and_then(|n| MotionPublisher::create(&n, dt_ns).map(|p| (n, p)))
                    {
                        Ok((n, p)) => (Some(n), Some(p)),
                        Err(e) => {
                            let _ = ready_tx.send(Err(e.to_string()));
                            return None;
                        }
                    }
                } else {
                    (None, None)
                };
                let _ = ready_tx.send(Ok(()));
                let mut sink = LoopSink {
                    iox: publisher,
                    handoffs,
                };
                let report = pacing::run_paced(&mut exec, &mut sink, policy, &rt, &STOP);
                let fails = sink
                    .iox
                    .as_ref()
                    .map_or((0, 0), |p| (p.send_failures, p.notify_failures));
                drop(sink);
                drop(node);
                Some((exec, report, fails))
            })?;
        let started = ready_rx.recv();
        if iceoryx && matches!(started, Ok(Ok(()))) {
            println!(
                "publishing on iceoryx2 {MOTION_SERVICE}, commands on {COMMAND_SERVICE}, events on {EVENT_SERVICE}"
            );
        }
        let joined = loop_thread.join();
        let control_report = control
            .finish()
            .map_err(|_| anyhow::anyhow!("control thread panicked"))?;
        let ros_stats = match ros_bridge {
            Some(b) => Some(
                b.finish()
                    .map_err(|_| anyhow::anyhow!("ROS thread panicked"))?,
            ),
            None => None,
        };
        let collector = drain
            .finish()
            .map_err(|_| anyhow::anyhow!("drain thread panicked"))?;
        match started {
            Ok(Ok(())) => {}
            Ok(Err(e)) => bail!("{e}"),
            Err(_) => bail!("the loop thread ended while starting"),
        }
        let (exec, report, (iox_send_failures, iox_notify_failures)) = joined
            .map_err(|_| anyhow::anyhow!("loop thread panicked"))?
            .ok_or_else(|| anyhow::anyhow!("the loop thread did not run"))?;
        if let Some(w) = report.warning() {
            eprintln!("launchsim: {w}");
        }
        if !report.granted.is_empty() {
            println!("real-time: {}", report.granted.join(", "));
        }
        Ok((
            exec.stats().clone(),
            collector,
            BridgeReport {
                control: control_report,
                ros: ros_stats,
                iox_send_failures,
                iox_notify_failures,
                iceoryx,
            },
        ))
    }
}

fn print_bridges(b: &BridgeReport) {
    let c = &b.control;
    println!(
        "loop heap: {} system allocations, {} from the RT pool (iceoryx2 sample state)",
        rt_core::rt_alloc::system_allocations_on_rt_threads(),
        rt_core::rt_alloc::pool_allocations()
    );
    println!("bridges:");
    println!(
        "  commands: {} received, {} rejected at intake ({} by the rate limit); {} events published",
        c.intake.received, c.intake.rejected, c.intake.rate_limited, c.events
    );
    if b.iceoryx {
        println!(
            "  iceoryx2: frame send failures {}, notify failures {}, event send failures {}",
            b.iox_send_failures, b.iox_notify_failures, c.iox_event_failures
        );
    }
    if let Some(r) = &b.ros {
        println!(
            "  ROS 2: {} frames published of {} taken, {} events, {} service calls ({} succeeded), {} topic commands, {} write failures",
            r.published,
            r.frames,
            r.events,
            r.service_calls,
            r.service_successes,
            r.topic_commands,
            r.write_failures
        );
    }
    if let Some(d) = &c.last_diagnostics {
        let lost: Vec<String> = d
            .overflows
            .iter()
            .filter(|(_, v)| *v > 0)
            .map(|(n, v)| format!("{n} {v}"))
            .collect();
        if !lost.is_empty() {
            println!("  overflows: {}", lost.join(", "));
        }
    }
}

pub fn paced(a: PacedArgs) -> Result<()> {
    let plan = plan(&a.common)?;
    let ros = a.bridges.ros_config()?;
    if ros.is_some() {
        bridges::ros::check_distro(std::env::var("ROS_DISTRO").ok().as_deref())?;
    }
    let mut intake = IntakeConfig::new(
        plan.dt_ns,
        plan.ticks - 1,
        plan.profile.elevation_deg().to_radians(),
    );
    intake.programs = plan
        .profile
        .programs
        .iter()
        .map(|p| NamedProgram {
            name: p.name.clone(),
            offsets_ns: p.offsets_ns.clone(),
        })
        .collect();
    let job = PacedJob {
        plan_ticks: plan.ticks,
        fire_ticks: plan.fire_ticks.clone(),
        policy: match a.overrun {
            Overrun::CatchUp => OverrunPolicy::CatchUp {
                max_late: a.max_late,
            },
            Overrun::Skip => OverrunPolicy::Skip,
        },
        rt: a.rt.config(),
        collector: Collector::new(a.common.csv.as_ref(), plan.dt_ns)?,
        iceoryx: !a.bridges.no_iceoryx,
        ros,
        intake,
    };
    let (stats, collector, bridges) = motion_profiles::build(&plan.profile, plan.dt_ns, job)??;
    if STOP.load(Ordering::Relaxed) {
        println!("stopped by signal at tick {}", stats.ticks + stats.dropped);
    }
    let r = finish_report(&plan, collector, &stats);
    print_bridges(&bridges);
    let w = &stats.wake_latency_ns;
    println!(
        "RESULT wake_latency_us p50={:.1} p99={:.1} p99.9={:.1} max={:.1} ticks={} late={} overruns={} dropped={}",
        w.quantile(0.5) as f64 / 1e3,
        w.quantile(0.99) as f64 / 1e3,
        w.quantile(0.999) as f64 / 1e3,
        w.max() as f64 / 1e3,
        stats.ticks,
        stats.late,
        stats.overruns,
        stats.dropped
    );
    r
}

struct OfflineJob {
    plan_ticks: u64,
    fire_ticks: Vec<u64>,
    collector: Collector,
}

impl ModelVisitor for OfflineJob {
    type Output = Result<(LoopStats, Collector)>;

    fn visit<M: Model + 'static>(mut self, model: M) -> Self::Output {
        let events = Handoff::<Event>::new(4096);
        let (tx, rx) = command_queue(256);
        schedule_fires(&tx, &self.fire_ticks)?;
        let mut exec = Executive::new(model, self.plan_ticks - 1, Some(rx), events.clone());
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
        fire_ticks: plan.fire_ticks.clone(),
        collector: Collector::new(a.common.csv.as_ref(), plan.dt_ns)?,
    };
    let (stats, collector) = motion_profiles::build(&plan.profile, plan.dt_ns, job)??;
    finish_report(&plan, collector, &stats)
}
