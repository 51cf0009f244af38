//! `launchsim run`: the paced executive with its bridges — the loop thread
//! (iceoryx2 publisher and frame handoffs), the control thread (commands in,
//! events out), the ROS 2 thread, the recorder, the flight thread and the
//! collector — started, joined and reported in that order.

use std::path::PathBuf;
use std::time::Duration;

use bridges::control::{self, ControlPortsSpec};
use bridges::drain;
use bridges::fanout::LoopSink;
use bridges::intake::{Intake, IntakeConfig, NamedProgram};
use bridges::iox::{COMMAND_SERVICE, EVENT_SERVICE, MOTION_SERVICE};
use bridges::motion_thread;
use bridges::ros::{self, RosConfig, RosPorts};
use motion_profiles::ModelVisitor;
use rt_core::command::{Event, Handoff, command_queue};
use rt_core::executive::Executive;
use rt_core::pacing::{self, OverrunPolicy};
use rt_core::rt_setup::RtConfig;
use rt_core::time::NS_PER_S;
use rt_core::{LiveStats, LoopStats, Model, MotionFrame};
use std::fmt::Write as _;

use recordings::recorder::{self, RecorderConfig, RecorderPorts};

use crate::bridge_summary::{BridgeReport, write_bridges};
use crate::collector::{Collector, finish_report};
use crate::error::{Error, Result, invalid};
use crate::plan::{Plan, cueing, schedule_commands};
pub use crate::run_record::RecordOptions;
use crate::run_record::{RunFacts, record_config, topic_names};
use crate::signal::{install_stop_signal, stop_flag, stopped};

/// How a paced run publishes and records.
#[derive(Clone, Debug)]
pub struct PacedOptions {
    /// What to do when ticks fall behind.
    pub overrun: OverrunPolicy,
    /// The loop thread's real-time setup.
    pub rt: RtConfig,
    /// Publish on iceoryx2 and take commands from it.
    pub iceoryx: bool,
    /// The ROS 2 node, if any.
    pub ros: Option<RosConfig>,
    /// Record to MCAP, if given.
    pub record: Option<RecordOptions>,
    /// Write every frame to this CSV file.
    pub csv: Option<PathBuf>,
    /// Serve the live Foxglove view.
    pub foxglove: Option<crate::view::ViewOptions>,
    /// Outputs to platform controllers named on the command line (the
    /// platform profile's `[output]` tables come first).
    pub outputs: Vec<motion_profiles::output::OutputDecl>,
    /// Before the loop starts, wait for this many iceoryx2 motion
    /// subscribers, at most this long (none: start at once).
    pub wait_subscribers: Option<(usize, Duration)>,
    /// With outputs and a scripted engage, wait at most this long for
    /// every output's controller to be ready before the loop starts (zero:
    /// start at once).
    pub wait_outputs: Duration,
}

struct PacedJob<'a> {
    say: &'a dyn Fn(&str),
    warn: &'a dyn Fn(&str),
    plan_ticks: u64,
    commands: Vec<(u64, rt_core::CommandKind)>,
    cueing: rt_core::cueing::Cueing,
    policy: OverrunPolicy,
    rt: RtConfig,
    collector: Collector,
    iceoryx: bool,
    wait_subscribers: Option<(usize, Duration)>,
    wait_outputs: Duration,
    ros: Option<RosConfig>,
    intake: IntakeConfig,
    record: Option<RecorderConfig>,
    flight: Option<motion_profiles::RoundFlight>,
    /// What runs, for the status on iceoryx2.
    status: bridges::status::StatusRecord,
    view: Option<stations::foxglove_view::ViewConfig>,
    outputs: Vec<stations::outputs::spec::OutputSpec>,
}

use bridges::control::overflow_counter as handoff_counter;

type LoopResult<M> = (Executive<M>, rt_core::rt_setup::RtReport);

impl ModelVisitor for PacedJob<'_> {
    type Output = Result<(LoopStats, Collector, BridgeReport)>;

    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let dt_ns = model.dt_ns();
        let exec_events = Handoff::<Event>::new(4096);
        let collector_events = Handoff::<Event>::new(8192);
        let collector_frames = Handoff::<MotionFrame>::new(8192);
        let live = Handoff::<LiveStats>::new(4);
        let (tx, rx) = command_queue(256);
        let output_tx = tx.clone();
        let output_tx_for_control = tx.clone();
        let platform_cfg = self.cueing.config().clone();
        let mut exec = Executive::new(model, self.plan_ticks - 1, Some(rx), exec_events.clone())
            .with_platform(self.cueing)?;
        exec.set_live_stats(live.clone(), (NS_PER_S / dt_ns).max(1));
        // Outputs drive a real platform: a planned end parks it first.
        exec.set_park_at_end(!self.outputs.is_empty());
        let mut intake_cfg = self.intake;
        intake_cfg.first_id = self.commands.len() as u64 + 1;
        let intake = Intake::new(intake_cfg, tx, exec.progress());

        let mut handoffs = vec![collector_frames.clone()];
        let mut counters = vec![
            handoff_counter("frames not taken by the collector", &collector_frames),
            handoff_counter("statistics snapshots superseded", &live),
        ];
        // iceoryx2 publishes from a thread of its own: it connects clients
        // inside `send`, with heap and system calls (bridges::motion_thread).
        // Dropped on an error below, it stops.
        let (motion, outlet) = if self.iceoryx {
            let (t, outlet) = motion_thread::spawn(dt_ns, &self.rt)?;
            counters.push(handoff_counter(
                "frames not taken by the iceoryx2 motion thread",
                outlet.handoff(),
            ));
            (Some(t), Some(outlet))
        } else {
            (None, None)
        };
        // Clients that must see tick 0 connect now (the service exists).
        if let Some((n, timeout)) = self.wait_subscribers.filter(|_| motion.is_some()) {
            install_stop_signal();
            (self.say)(&format!(
                "waiting for {n} subscriber(s) on iceoryx2 {MOTION_SERVICE} (at most {:.1} s)",
                timeout.as_secs_f64()
            ));
            let have = bridges::iox::wait_for_motion_subscribers(n, timeout, &stopped)?;
            (self.say)(&format!(
                "{have} subscriber(s) on {MOTION_SERVICE}: starting"
            ));
        }
        let mut spec = ControlPortsSpec {
            exec_events: exec_events.clone(),
            live: live.clone(),
            collector_events: collector_events.clone(),
            ros_commands: None,
            ros_events: None,
            ros_diagnostics: None,
            recorder_events: None,
            recorder_events_through: None,
            view_events: None,
            recorder_diagnostics: None,
            recorder_health: None,
            outputs: Vec::new(),
            output_commands: Some(output_tx_for_control.clone()),
            counters: Vec::new(),
            iceoryx: self.iceoryx,
            status: Some(self.status),
            flights: None,
        };
        // Outputs first: a link that cannot open stops the run before any
        // other thread has started (the motion thread stops when dropped).
        let outputs = crate::outputs::start(
            self.outputs,
            dt_ns as f64 * 1e-9,
            &platform_cfg,
            &output_tx,
            &mut handoffs,
            &mut counters,
            &mut spec,
            self.say,
        )?;
        // A scripted engage waits for the controllers (bounded).
        let scripted_engage = self
            .commands
            .iter()
            .any(|c| c.1 == rt_core::CommandKind::Engage);
        if scripted_engage && !self.wait_outputs.is_zero() && !spec.outputs.is_empty() {
            install_stop_signal();
            if let Err(e) = crate::outputs::wait_ready(&spec.outputs, self.wait_outputs, self.say) {
                let _ = crate::outputs::finish(outputs);
                return Err(e);
            }
        }
        // After the outputs' first reports (a Moog's "waiting", then its
        // "ready"): the queue is first in, first out, so they apply at tick
        // 0 before any engage.
        schedule_commands(&output_tx, &self.commands)?;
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
                counters.push(handoff_counter(
                    "frames not taken by the ROS thread",
                    &frames,
                ));
                counters.push(handoff_counter(
                    "diagnostics snapshots superseded",
                    &ports.diagnostics,
                ));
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
                (self.say)(&format!("publishing on {desc}"));
                Some(b)
            }
        };
        let recorder = match self.record {
            None => None,
            Some(cfg) => {
                let ports = RecorderPorts {
                    frames: Handoff::new(16_384),
                    events: Handoff::new(8192),
                    diagnostics: Handoff::new(4),
                    health: Default::default(),
                    events_through: Some(Default::default()),
                };
                spec.recorder_events_through = ports.events_through.clone();
                spec.recorder_health = Some(ports.health.clone());
                counters.push(handoff_counter(
                    "frames not taken by the recorder",
                    &ports.frames,
                ));
                spec.recorder_events = Some(ports.events.clone());
                spec.recorder_diagnostics = Some(ports.diagnostics.clone());
                handoffs.push(ports.frames.clone());
                let path = cfg.path.clone();
                match recorder::spawn(cfg, ports) {
                    Ok(r) => {
                        (self.say)(&format!("recording to {}", path.display()));
                        Some(r)
                    }
                    Err(e) => {
                        if let Some(b) = ros_bridge {
                            let _ = b.finish();
                        }
                        return Err(e.into());
                    }
                }
            }
        };
        let view = self.view.and_then(|cfg| {
            crate::view::start(
                cfg,
                &mut handoffs,
                &mut counters,
                &mut spec,
                self.say,
                self.warn,
            )
        });
        // Rounds fly on their own thread, off the loop and the control thread.
        let flights = match self.flight {
            None => None,
            Some(fly) => {
                let (worker, ports) = bridges::flights::spawn(fly)
                    .map_err(Error::io("starting the flight thread"))?;
                counters.push(handoff_counter(
                    "rounds not taken by the flight thread",
                    &ports.exits,
                ));
                counters.push(handoff_counter(
                    "impacts not taken by the control thread",
                    &ports.impacts,
                ));
                spec.flights = Some(ports);
                Some(worker)
            }
        };
        spec.counters = counters;
        // A failure to start one thread stops those already started.
        let control = match control::spawn(intake, spec) {
            Ok(c) => c,
            Err(e) => {
                if let Some(b) = ros_bridge {
                    let _ = b.finish();
                }
                if let Some(w) = flights {
                    let _ = w.finish();
                }
                return Err(e.into());
            }
        };
        let drain = match drain::spawn(
            collector_frames,
            collector_events,
            self.collector,
            Duration::from_millis(10),
        )
        .map_err(Error::io("starting the drain thread"))
        {
            Ok(d) => d,
            Err(e) => {
                let _ = control.finish();
                if let Some(w) = flights {
                    let _ = w.finish();
                }
                if let Some(b) = ros_bridge {
                    let _ = b.finish();
                }
                return Err(e);
            }
        };
        if motion.is_some() {
            (self.say)(&format!(
                "publishing on iceoryx2 {MOTION_SERVICE}, commands on {COMMAND_SERVICE}, events on {EVENT_SERVICE}"
            ));
        }
        install_stop_signal();
        let policy = self.policy;
        let rt = self.rt;
        let loop_thread = std::thread::Builder::new()
            .name("launchsim-loop".into())
            .stack_size(8 << 20)
            .spawn(move || -> LoopResult<M> {
                let mut sink = LoopSink {
                    iox: outlet,
                    handoffs,
                };
                let report = pacing::run_paced(&mut exec, &mut sink, policy, &rt, stop_flag());
                (exec, report)
            })
            .map_err(Error::io("starting the loop thread"))?;
        let joined = loop_thread.join();
        // The loop has ended: the motion thread sends what is left.
        let motion_report = match motion {
            Some(t) => Some(t.finish().map_err(|_| Error::Panicked("iceoryx2 motion"))?),
            None => None,
        };
        // The outputs park their controllers (the platform is parked).
        let output_reports = crate::outputs::finish(outputs);
        let control_report = control.finish().map_err(|_| Error::Panicked("control"))?;
        // After the control thread: every event is in the view's handoff.
        let view_report = match view {
            Some(v) => Some(v.finish().map_err(|_| Error::Panicked("Foxglove view"))?),
            None => None,
        };
        // A panicked flight thread must not keep the recorder from closing
        // its file: the run fails only once everything is finished.
        let flight_panicked = flights.is_some_and(|w| w.finish().is_err());
        let mut end = std::collections::BTreeMap::new();
        let record_report = match recorder {
            Some(r) => {
                if let Ok((exec, report)) = joined.as_ref() {
                    let st = exec.stats();
                    end.insert("real-time granted".into(), report.granted.join(", "));
                    if let Some(w) = report.warning() {
                        end.insert("real-time warning".into(), w);
                    }
                    end.insert("ticks".into(), st.ticks.to_string());
                    end.insert("late ticks".into(), st.late.to_string());
                    end.insert("overruns".into(), st.overruns.to_string());
                    end.insert("dropped ticks".into(), st.dropped.to_string());
                    end.insert("faults".into(), st.faults.to_string());
                    end.insert("wake-up latency".into(), st.wake_latency_ns.summary());
                    end.insert("tick compute".into(), st.compute_ns.summary());
                }
                end.insert("stopped by signal".into(), stopped().to_string());
                // What the outputs did after the loop (their final park) is
                // in no event: it is in the recording's end record.
                if let Ok(reports) = output_reports.as_ref() {
                    for (i, o) in reports.iter().enumerate() {
                        end.insert(format!("output {}", i + 1), crate::outputs::line(o));
                    }
                }
                Some(r.finish(end).map_err(|_| Error::Panicked("recorder"))?)
            }
            None => None,
        };
        let ros_stats = match ros_bridge {
            Some(b) => Some(b.finish().map_err(|_| Error::Panicked("ROS"))?),
            None => None,
        };
        let collector = drain.finish().map_err(|_| Error::Panicked("drain"))?;
        if flight_panicked {
            invalid!(
                "the flight thread panicked: {} rounds not flown (an OVERFLOW event in the recording says so)",
                control_report.flights_unfinished
            );
        }
        let (exec, report) = joined.map_err(|_| Error::Panicked("loop"))?;
        if let Some(w) = report.warning() {
            (self.warn)(&w);
        }
        if !report.granted.is_empty() {
            (self.say)(&format!("real-time: {}", report.granted.join(", ")));
        }
        Ok((
            exec.stats().clone(),
            collector,
            BridgeReport {
                outputs: output_reports?,
                record: record_report,
                control: control_report,
                ros: ros_stats,
                motion: motion_report,
                view: view_report,
            },
        ))
    }
}

/// Runs `plan` paced in real time with its bridges; `say` receives the
/// lines worth telling while it starts (where it publishes and records),
/// `warn_fn` what the machine did not grant (real-time measures). Gives
/// the report (see [`finish_report`]).
pub fn paced(
    plan: &Plan,
    o: PacedOptions,
    say: &dyn Fn(&str),
    warn_fn: &dyn Fn(&str),
) -> Result<(String, Option<Error>)> {
    if o.ros.is_some() {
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
            laying: p.laying,
            elevation_rad: p.laying_deg.map(|(e, _)| e.to_radians()),
        })
        .collect();
    intake.isolation =
        motion_profiles::isolation_check(&plan.profile).map(bridges::intake::IsolationCheck);
    let record = o.record.as_ref().map(|r| {
        let facts = RunFacts {
            overrun: o.overrun,
            rt: &o.rt,
            iceoryx: o.iceoryx,
        };
        record_config(&facts, r, plan, o.ros.as_ref())
    });
    if let Some(r) = record.as_ref().filter(|r| r.split_every_ticks.is_none()) {
        warn_fn(&format!(
            "warning: recording {} as one file: its chunk index grows ~1.7 KB/s (~6 MiB an hour) until the file closes; --split-every bounds it",
            r.path.display()
        ));
    }
    let job = PacedJob {
        say,
        warn: warn_fn,
        record,
        plan_ticks: plan.ticks,
        commands: plan.commands.clone(),
        cueing: cueing(&plan.platform, plan.dt_ns)?,
        policy: o.overrun,
        rt: o.rt.clone(),
        collector: Collector::new(o.csv.as_deref(), plan.dt_ns)?,
        iceoryx: o.iceoryx,
        wait_subscribers: o.wait_subscribers,
        wait_outputs: o.wait_outputs,
        ros: o.ros.clone(),
        intake,
        flight: motion_profiles::flight_of(&plan.profile).filter(|_| plan.flights),
        status: bridges::status::StatusRecord::identity(
            plan.profile.model_name(),
            &plan.profile.source,
            &plan
                .profile
                .programs
                .iter()
                .map(|p| p.name.clone())
                .collect::<Vec<_>>(),
        ),
        outputs: crate::outputs::specs(&plan.platform.outputs, &o.outputs, plan.dt_ns)?,
        view: o.foxglove.as_ref().map(|v| {
            let (ns, prefix) = topic_names(o.ros.as_ref(), o.record.as_ref());
            crate::view::config(v, plan, ns, prefix)
        }),
    };
    let (stats, collector, bridges) = motion_profiles::build(&plan.profile, plan.dt_ns, job)??;
    let mut out = String::new();
    if stopped() {
        line!(
            out,
            "stopped by signal at tick {}",
            stats.ticks + stats.dropped
        );
    }
    let (text, error) = finish_report(plan, collector, &stats, Some(&bridges.control.impacts));
    out.push_str(&text);
    write_bridges(&mut out, &bridges);
    line!(out, "{}", stats.result_line());
    Ok((out, error))
}
