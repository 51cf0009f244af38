//! The control thread: between the loop's event handoff and the world.
//!
//! Every iteration it
//! 1. takes the executive's events, forwards them unchanged to the run's
//!    collector (run log, report), and publishes each as an [`EventRecord`]
//!    with the next sequence number on iceoryx2 `launchsim/events` and to the
//!    ROS bridge;
//! 2. takes commands from iceoryx2 `launchsim/command` and from the ROS
//!    bridge and passes them through the [`Intake`];
//! 3. hands every round that left its tube to the flight thread
//!    ([`crate::flights`]) and publishes each impact it flies as a
//!    `ROUND_IMPACT` event; a stopping thread waits for the flights still
//!    under way (at most [`FLIGHT_WAIT`]);
//! 4. turns the loop's 1 Hz [`LiveStats`] into a [`Diagnostics`] snapshot for
//!    `/diagnostics`;
//! 5. sleeps up to 10 ms, woken early by a client's notification (not by the
//!    loop's events: those wait at most 10 ms; waking every millisecond cost
//!    iceoryx2 subscribers on the other core latency, BENCHMARKS.md).
//!
//! It is a normal thread; the loop never waits for it (all its inputs are
//! bounded lock-free handoffs whose overflows are counted).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use rt_core::command::{Event, Handoff};
use rt_core::pacing::{monotonic_ns, realtime_ns};
use rt_core::stats::LiveStats;

use crate::diag::Diagnostics;
use crate::intake::{Intake, IntakeStats};
use crate::iox::{self, ControlPorts, IoxError};
use crate::wire::{CommandRecord, EventRecord, event_kind, state};

/// Most iceoryx2 commands taken per iteration (the rest wait in its buffer).
const MAX_COMMANDS_PER_ITERATION: usize = 20_000;

/// How long a stopping control thread waits for flights under way (a
/// 9M22U flight takes about 10 ms to compute; a full salvo's 40 fit
/// easily).
pub const FLIGHT_WAIT: Duration = Duration::from_secs(10);

/// Impacts kept for the run's report, at most.
const MAX_REPORTED_IMPACTS: usize = 10_000;

/// A named overflow counter of some handoff, read for diagnostics.
pub type OverflowCounter = (&'static str, Arc<dyn Fn() -> u64 + Send + Sync>);

/// The counter of a handoff's overflows, named.
pub fn overflow_counter<T: Send + 'static>(
    name: &'static str,
    h: &Arc<Handoff<T>>,
) -> OverflowCounter {
    let h = h.clone();
    (name, Arc::new(move || h.overflows()))
}

/// Inputs and outputs of the control thread.
pub struct ControlPortsSpec {
    /// The executive's events.
    pub exec_events: Arc<Handoff<Event>>,
    /// The loop's statistics snapshots.
    pub live: Arc<Handoff<LiveStats>>,
    /// Where the executive's events go on unchanged (the run's collector).
    pub collector_events: Arc<Handoff<Event>>,
    /// Commands from the ROS bridge.
    pub ros_commands: Option<Arc<Handoff<CommandRecord>>>,
    /// Events to the ROS bridge.
    pub ros_events: Option<Arc<Handoff<EventRecord>>>,
    /// Diagnostics to the ROS bridge.
    pub ros_diagnostics: Option<Arc<Handoff<Diagnostics>>>,
    /// Events to the recorder.
    pub recorder_events: Option<Arc<Handoff<EventRecord>>>,
    /// Set after each pass over the loop's events: every event of a tick
    /// below it is in `recorder_events` (or counted as its overflow). The
    /// recorder splits a part only once it covers the part's last tick.
    pub recorder_events_through: Option<Arc<std::sync::atomic::AtomicU64>>,
    /// Events to the live view (it counts what it could not take).
    pub view_events: Option<Arc<Handoff<EventRecord>>>,
    /// Diagnostics to the recorder.
    pub recorder_diagnostics: Option<Arc<Handoff<Diagnostics>>>,
    /// The recorder's health (for `/diagnostics`).
    pub recorder_health: Option<Arc<crate::diag::RecorderHealth>>,
    /// The outputs to platform controllers, for `/diagnostics` and their
    /// watchdog (`OutputBoard::stalled_now`): a stalled output's fault goes
    /// to the executive through `output_commands`, as the output's own
    /// report would (`Output` command, its id).
    pub outputs: Vec<Arc<crate::diag::OutputBoard>>,
    /// Where a stalled output's fault is sent (the executive's queue).
    pub output_commands: Option<rt_core::command::CommandSender>,
    /// Overflow counters reported in diagnostics.
    pub counters: Vec<OverflowCounter>,
    /// Serve iceoryx2 commands and events.
    pub iceoryx: bool,
    /// What runs, for the status on iceoryx2 ([`crate::status`]; with
    /// `iceoryx`).
    pub status: Option<crate::status::StatusRecord>,
    /// The flight thread, for models whose rounds fly.
    pub flights: Option<crate::flights::FlightPorts>,
}

/// What the control thread did.
#[derive(Clone, Debug, Default)]
pub struct ControlReport {
    /// Intake counters.
    pub intake: IntakeStats,
    /// Output threads found stalled (their faults reported for them).
    pub output_stalls: u64,
    /// Of those reports, the ones the command queue could not take at once.
    pub output_stall_reports_retried: u64,
    /// Events published (sequence numbers handed out).
    pub events: u64,
    /// Events iceoryx2 could not send.
    pub iox_event_failures: u64,
    /// iceoryx2 receive errors on the command service.
    pub iox_receive_failures: u64,
    /// Statuses iceoryx2 could not send.
    pub iox_status_failures: u64,
    /// Events the collector handoff could not take.
    pub collector_overflows: u64,
    /// Events the ROS handoff could not take.
    pub ros_event_overflows: u64,
    /// Events the recorder's handoff could not take.
    pub recorder_event_overflows: u64,
    /// The last diagnostics snapshot.
    pub last_diagnostics: Option<Diagnostics>,
    /// Rounds handed to the flight thread.
    pub flights_sent: u64,
    /// Impacts taken back from it (and published).
    pub impacts_received: u64,
    /// Rounds the flight thread's handoff could not take (not flown).
    pub flight_overflows: u64,
    /// Flights not finished when the thread stopped (after [`FLIGHT_WAIT`]).
    pub flights_unfinished: u64,
    /// Impacts published, with their exit's tick (the first
    /// `MAX_REPORTED_IMPACTS`).
    pub impacts: Vec<(u64, rt_core::model::RoundImpact)>,
}

/// A running control thread.
pub struct Control {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<ControlReport>,
}

impl Control {
    /// Handles what is left (events of the last ticks), announces
    /// `STOPPING`, and returns the report.
    pub fn finish(self) -> std::thread::Result<ControlReport> {
        self.stop.store(true, Ordering::Release);
        self.handle.join()
    }
}

struct Emitter {
    dt_ns: u64,
    ports: Option<ControlPorts>,
    ros: Option<Arc<Handoff<EventRecord>>>,
    recorder: Option<Arc<Handoff<EventRecord>>>,
    view: Option<Arc<Handoff<EventRecord>>>,
    report: ControlReport,
    dirty: bool,
}

impl Emitter {
    fn emit(&mut self, mut r: EventRecord) {
        self.report.events += 1;
        r.seq = self.report.events;
        r.wall_time_ns = realtime_ns();
        r.sim_time_ns = r.tick.saturating_mul(self.dt_ns);
        if let Some(p) = &self.ports
            && p.publish_event(&r).is_err()
        {
            self.report.iox_event_failures += 1;
        }
        if let Some(h) = &self.ros
            && !h.push(r)
        {
            self.report.ros_event_overflows += 1;
        }
        if let Some(h) = &self.recorder
            && !h.push(r)
        {
            self.report.recorder_event_overflows += 1;
        }
        if let Some(h) = &self.view {
            // Counted by the handoff itself (the summary's overflow lines).
            let _ = h.push(r);
        }
        self.dirty = true;
    }

    fn flush(&mut self) {
        if self.dirty {
            if let Some(p) = &self.ports {
                p.notify_events();
            }
            self.dirty = false;
        }
    }

    fn state(&mut self, s: u32, tick: u64, text: &str) {
        let mut e = EventRecord {
            kind: event_kind::STATE,
            reason: s,
            tick,
            ..EventRecord::default()
        };
        e.set_text(text);
        self.emit(e);
        self.flush();
    }
}

/// Starts the control thread; returns once its iceoryx2 services exist.
pub fn spawn(mut intake: Intake, spec: ControlPortsSpec) -> Result<Control, IoxError> {
    let stop = Arc::new(AtomicBool::new(false));
    let stop_in = stop.clone();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), IoxError>>();
    let handle = std::thread::Builder::new()
        .name("launchsim-control".into())
        .spawn(move || {
            let ports = if spec.iceoryx {
                match iox::node("launchsim-control").and_then(|n| {
                    let p = ControlPorts::create(&n)?;
                    let s = match &spec.status {
                        Some(_) => Some(crate::status::StatusPublisher::create(&n)?),
                        None => None,
                    };
                    Ok((n, (p, s)))
                }) {
                    Ok(np) => Some(np),
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return ControlReport::default();
                    }
                }
            } else {
                None
            };
            let (_node, ports, status) = match ports {
                Some((n, (p, s))) => (Some(n), Some(p), s),
                None => (None, None, None),
            };
            let identity = crate::status::StatusRecord {
                dt_ns: intake.dt_ns(),
                ..spec.status.unwrap_or_default()
            };
            let _ = ready_tx.send(Ok(()));
            let mut em = Emitter {
                dt_ns: intake.dt_ns(),
                ports,
                ros: spec.ros_events.clone(),
                recorder: spec.recorder_events.clone(),
                view: spec.view_events.clone(),
                report: ControlReport::default(),
                dirty: false,
            };
            em.state(state::RUNNING, 0, "driver running");
            if let Some(s) = &status {
                if s.publish(&identity).is_err() {
                    em.report.iox_status_failures += 1;
                }
            }
            let mut last_overflows: Vec<(&'static str, u64)> = Vec::new();
            let mut stopping_since: Option<std::time::Instant> = None;
            loop {
                let stopping = stop_in.load(Ordering::Acquire);
                // Only the loop's events keep a stopping thread alive: commands
                // still arriving then are rejected, but cannot hold it up.
                let mut any = false;
                // Read before the pass (acquire): every event of the ticks
                // below it is in the handoff by now.
                let through = intake.now_tick();
                while let Some(e) = spec.exec_events.pop() {
                    any = true;
                    if !spec.collector_events.push(e) {
                        em.report.collector_overflows += 1;
                    }
                    let r = intake.translate(&e);
                    em.emit(r);
                    if let (Event::RoundExit { tick, exit }, Some(f)) = (e, &spec.flights) {
                        if f.send(tick, exit) {
                            em.report.flights_sent += 1;
                        } else {
                            em.report.flight_overflows += 1;
                        }
                    }
                }
                if let Some(w) = &spec.recorder_events_through {
                    w.store(through, Ordering::Release);
                }
                if let Some(f) = &spec.flights {
                    while let Some((tick, impact)) = f.impacts.pop() {
                        em.report.impacts_received += 1;
                        em.emit(crate::intake::round_impact_record(tick, em.dt_ns, &impact));
                        if em.report.impacts.len() < MAX_REPORTED_IMPACTS {
                            em.report.impacts.push((tick, impact));
                        }
                    }
                }
                let now = monotonic_ns();
                if let Some(rc) = &spec.ros_commands {
                    while let Some(c) = rc.pop() {
                        any |= !stopping;
                        submit(&mut intake, &mut em, &c, now, stopping);
                    }
                }
                if em.ports.is_some() {
                    for _ in 0..MAX_COMMANDS_PER_ITERATION {
                        let next = em.ports.as_ref().map(|p| p.next_command());
                        match next {
                            Some(Ok(Some(c))) => {
                                any |= !stopping;
                                submit(&mut intake, &mut em, &c, now, stopping);
                            }
                            Some(Err(_)) => {
                                em.report.iox_receive_failures += 1;
                                break;
                            }
                            _ => break,
                        }
                    }
                }
                intake.poll(now, &mut |r| em.emit(r));
                while let Some(l) = spec.live.pop() {
                    let d = Diagnostics {
                        live: l,
                        intake: intake.stats(),
                        overflows: overflow_counts(&spec.counters, &em.report),
                        recorder: spec.recorder_health.as_ref().map(|h| h.status()),
                        outputs: spec.outputs.iter().map(|o| o.get()).collect(),
                    };
                    // Every loss also becomes an event (and so is in the recording).
                    let mut counted = d.overflows.clone();
                    counted.push(("loop: events not taken", l.event_overflows));
                    for e in crate::diag::overflow_events(&last_overflows, &counted, l.next_tick) {
                        em.emit(e);
                    }
                    last_overflows = counted;
                    if let Some(h) = &spec.ros_diagnostics {
                        h.push(d.clone());
                    }
                    if let Some(h) = &spec.recorder_diagnostics {
                        h.push(d.clone());
                    }
                    if let Some(s) = &status {
                        let wall = rt_core::pacing::realtime_ns();
                        if s.publish(&identity.with_live(&l, em.dt_ns, wall)).is_err() {
                            em.report.iox_status_failures += 1;
                        }
                    }
                    em.report.last_diagnostics = Some(d);
                }
                em.flush();
                // Flights under way keep a stopping thread alive, for a while.
                let unfinished = spec.flights.as_ref().map_or(0, |f| {
                    em.report
                        .flights_sent
                        .saturating_sub(f.flown.load(Ordering::Acquire))
                });
                let flying = spec.flights.as_ref().is_some_and(|f| f.alive());
                if stopping && !any && unfinished > 0 && flying {
                    let since = *stopping_since.get_or_insert_with(std::time::Instant::now);
                    if since.elapsed() < FLIGHT_WAIT {
                        std::thread::sleep(Duration::from_millis(1));
                        continue;
                    }
                }
                if stopping && !any && spec.flights.as_ref().is_none_or(|f| f.impacts.is_empty()) {
                    // What was lost since the last diagnostics, and the
                    // flights that did not finish, go into the event log
                    // (and so the recording) before it closes.
                    // Exactly: sent, less those published and those whose
                    // impact the handoff dropped (counted on their own).
                    let unfinished = spec.flights.as_ref().map_or(0, |f| {
                        em.report
                            .flights_sent
                            .saturating_sub(em.report.impacts_received + f.impacts.overflows())
                    });
                    em.report.flights_unfinished = unfinished;
                    let tick = intake.now_tick();
                    let mut counted = overflow_counts(&spec.counters, &em.report);
                    counted.push(("loop: events not taken", spec.exec_events.overflows()));
                    for e in crate::diag::overflow_events(&last_overflows, &counted, tick) {
                        em.emit(e);
                    }
                    if unfinished > 0 {
                        let mut e = EventRecord {
                            kind: event_kind::OVERFLOW,
                            tick,
                            count: unfinished,
                            ..EventRecord::default()
                        };
                        e.set_text(&format!(
                            "{unfinished} rounds not flown: the flight thread {}",
                            if flying {
                                "did not finish them in time"
                            } else {
                                "ended"
                            }
                        ));
                        em.emit(e);
                    }
                    em.state(state::STOPPING, tick, "driver stopping");
                    em.report.intake = intake.stats();
                    return em.report;
                }
                if let Some(tx) = &spec.output_commands {
                    let now = rt_core::pacing::monotonic_ns();
                    for (i, b) in spec.outputs.iter().enumerate() {
                        if b.stalled_now(now) {
                            let c = rt_core::command::output_stall_report(i as u8);
                            em.report.output_stalls += 1;
                            if tx.send(c).is_err() {
                                // Queue full: retried at the next round.
                                em.report.output_stall_reports_retried += 1;
                                b.take_stalled();
                            }
                        }
                    }
                }
                if !any {
                    match &em.ports {
                        Some(p) => p.wait_for_commands(Duration::from_millis(10)),
                        None => std::thread::sleep(Duration::from_millis(10)),
                    }
                }
            }
        })
        .map_err(|e| IoxError(format!("spawning the control thread: {e}")))?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok(Control { stop, handle }),
        Ok(Err(e)) => {
            let _ = handle.join();
            Err(e)
        }
        Err(_) => Err(IoxError("the control thread ended while starting".into())),
    }
}

/// Every named overflow count: the handoffs' and the control thread's own
/// (the diagnostics' list, and what overflow events are made from).
fn overflow_counts(
    counters: &[OverflowCounter],
    report: &ControlReport,
) -> Vec<(&'static str, u64)> {
    counters
        .iter()
        .map(|(n, f)| (*n, f()))
        .chain([
            (
                "control: collector event overflows",
                report.collector_overflows,
            ),
            ("control: ROS event overflows", report.ros_event_overflows),
        ])
        .collect()
}

fn submit(intake: &mut Intake, em: &mut Emitter, c: &CommandRecord, now: u64, stopping: bool) {
    if stopping {
        intake.reject_stopping(c, now, &mut |r| em.emit(r));
    } else {
        intake.submit(c, now, &mut |r| em.emit(r));
    }
}
