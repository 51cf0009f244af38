//! The executive: one tick = apply due commands → `model.step` → check →
//! frame → sink. The same code runs paced ([`crate::pacing`]) and offline
//! ([`Executive::run_offline`]); only the clock that calls [`Executive::tick`]
//! differs, so for the same run log both give the same frames bit for bit.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::command::{
    Command, CommandKind, CommandReceiver, Event, FaultKind, Handoff, RejectReason, StampedCommand,
    When,
};
use crate::cueing::{Cueing, PlatformCommand, PlatformRefusal, PlatformState};
use crate::frame::{MOTION_FRAME_VERSION, MotionFrame, PlatformSetpoint, flags};
use crate::model::{Model, ModelOutput};
use crate::stats::{LiveStats, LoopStats};

/// Capacity of the table of scheduled (future) commands.
pub const PENDING_CAPACITY: usize = 64;

/// The id of the park a stop by signal schedules ([`Executive::begin_stop`]).
pub const STOP_PARK_ID: u64 = u64::MAX;
/// At most this many commands are taken off the intake queue per tick, so a
/// flood of commands cannot stretch a tick; the rest wait in the queue.
pub const MAX_INTAKE_PER_TICK: usize = 32;

/// Where frames go. Implementations on the real-time path must not block or
/// allocate; returning `false` counts an overflow.
pub trait FrameSink {
    /// Takes one frame.
    fn publish(&mut self, frame: &MotionFrame) -> bool;
}

/// Collects frames in memory; grows, so for offline runs and tests only.
impl FrameSink for Vec<MotionFrame> {
    fn publish(&mut self, frame: &MotionFrame) -> bool {
        self.push(*frame);
        true
    }
}

impl FrameSink for Arc<Handoff<MotionFrame>> {
    #[inline]
    fn publish(&mut self, frame: &MotionFrame) -> bool {
        self.push(*frame)
    }
}

/// A sink that keeps nothing (benchmarks, `--no-output`).
pub struct NullSink;

impl FrameSink for NullSink {
    fn publish(&mut self, frame: &MotionFrame) -> bool {
        std::hint::black_box(frame);
        true
    }
}

#[derive(Clone, Copy)]
struct Pending {
    tick: u64,
    command: Command,
}

/// The real-time executive around one model.
pub struct Executive<M: Model> {
    model: M,
    dt_ns: u64,
    last_tick: u64,
    current: u64,
    pending: [Option<Pending>; PENDING_CAPACITY],
    intake: Option<CommandReceiver>,
    events: Arc<Handoff<Event>>,
    out: ModelOutput,
    stats: LoopStats,
    progress: Arc<AtomicU64>,
    live: Option<(Arc<Handoff<LiveStats>>, u64)>,
    cueing: Option<Box<Cueing>>,
    park_at_end: bool,
}

impl<M: Model> Executive<M> {
    /// An executive for `model` whose run ends at `last_tick` (commands
    /// scheduled after it are rejected). `events` receives every event.
    pub fn new(
        model: M,
        last_tick: u64,
        intake: Option<CommandReceiver>,
        events: Arc<Handoff<Event>>,
    ) -> Self {
        Self {
            dt_ns: model.dt_ns(),
            model,
            last_tick,
            current: 0,
            pending: [None; PENDING_CAPACITY],
            intake,
            events,
            out: ModelOutput::default(),
            stats: LoopStats::default(),
            progress: Arc::new(AtomicU64::new(0)),
            live: None,
            cueing: None,
            park_at_end: false,
        }
    }

    /// At its planned last tick a paced run parks the platform first, as a
    /// stop does (`begin_stop`): the runs that drive a real platform's
    /// controller (issue 18) end with it down.
    pub fn set_park_at_end(&mut self, on: bool) {
        self.park_at_end = on;
    }

    /// See [`Self::set_park_at_end`].
    pub fn park_at_end(&self) -> bool {
        self.park_at_end
    }

    /// Adds the motion-platform cueing stage. Without one, frames carry a
    /// zero platform setpoint and platform commands are rejected. The stage
    /// must have been built for this executive's tick (its filters and
    /// limits are discretised for it): a mismatch is refused.
    pub fn with_platform(mut self, cueing: Cueing) -> Result<Self, crate::cueing::PlatformError> {
        if cueing.dt_ns() != self.dt_ns {
            return Err(crate::cueing::PlatformError {
                key: "tick".into(),
                message: format!(
                    "the cueing stage was built for ticks of {} ns, the loop runs {} ns",
                    cueing.dt_ns(),
                    self.dt_ns
                ),
            });
        }
        self.cueing = Some(Box::new(cueing));
        Ok(self)
    }

    /// The cueing stage, if any.
    pub fn cueing(&self) -> Option<&Cueing> {
        self.cueing.as_deref()
    }

    /// The next tick to execute, readable from any thread (a release store
    /// per tick, after the tick's events are handed over): lets command
    /// intake turn relative times into ticks, and tells a reader that loads
    /// it with acquire that every event of the ticks before it is in the
    /// event handoff.
    pub fn progress(&self) -> Arc<AtomicU64> {
        self.progress.clone()
    }

    /// Publish a [`LiveStats`] snapshot into `to` every `every_ticks` ticks
    /// (paced runs; see [`Executive::publish_live_if_due`]).
    pub fn set_live_stats(&mut self, to: Arc<Handoff<LiveStats>>, every_ticks: u64) {
        self.live = Some((to, every_ticks.max(1)));
    }

    /// Called by the pacing layer after a tick's statistics are recorded:
    /// pushes a snapshot when one is due. One pass over each histogram, no
    /// allocation; a full handoff drops the snapshot (the next one supersedes it).
    pub fn publish_live_if_due(&mut self) {
        if let Some((to, every)) = &self.live
            && self.current % every == 0
        {
            let mut live = self.stats.live(self.current);
            let dt = self.dt_ns;
            live.platform = self.cueing.as_deref().map(|c| crate::stats::PlatformLive {
                state: c.state() as u32,
                stats: *c.stats(),
                park_bound_ns: c.bounds().park_ticks * dt,
                estop_bound_ns: c.bounds().estop_ticks * dt,
            });
            to.push(live);
        }
    }

    /// The tick length, ns.
    pub fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    /// The run's last tick.
    pub fn last_tick(&self) -> u64 {
        self.last_tick
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Counters so far (histograms are filled by the pacing layer).
    pub fn stats(&self) -> &LoopStats {
        &self.stats
    }

    /// Mutable counters, for the pacing layer.
    pub fn stats_mut(&mut self) -> &mut LoopStats {
        &mut self.stats
    }

    fn emit(&mut self, e: Event) {
        if !self.events.push(e) {
            self.stats.event_overflows += 1;
        }
    }

    fn reject(&mut self, command: Command, reason: RejectReason) {
        self.stats.rejected_commands += 1;
        let tick = self.current;
        self.emit(Event::Rejected {
            tick,
            command,
            reason,
        });
    }

    /// A stop was asked for (SIGTERM, SIGINT): parks the platform before the
    /// run ends. Schedules a park now (id [`STOP_PARK_ID`]) unless the platform
    /// is parked or already on its way down, and extends the run by the bound
    /// of the park (or of the e-stop under way), so that it finishes inside
    /// the run. Called again when dropped ticks carried the run past that
    /// end before the platform parked (a stall), it extends the run again
    /// from where it is: the end is always reached through park. Returns
    /// `false` when there is nothing to wait for (no platform, or parked):
    /// the run may end at once. No allocation.
    pub fn begin_stop(&mut self) -> bool {
        let Some(c) = self.cueing.as_ref() else {
            return false;
        };
        let b = *c.bounds();
        let state = c.state();
        let wait = match state {
            PlatformState::Parked => return false,
            PlatformState::EStop => b.estop_ticks,
            PlatformState::Parking => b.park_ticks,
            PlatformState::Engaging | PlatformState::Active => b.park_ticks,
        };
        // Extended first: the park is then due within the run even when
        // dropped ticks have carried it past its planned end.
        self.last_tick = self.last_tick.max(self.current + wait + 1);
        let parking = self
            .pending
            .iter()
            .flatten()
            .any(|p| p.command.kind == CommandKind::Park && p.command.id == STOP_PARK_ID);
        if matches!(state, PlatformState::Engaging | PlatformState::Active) && !parking {
            // Due now (the loop runs tick `current` next).
            self.schedule(Command {
                kind: CommandKind::Park,
                when: When::Now,
                id: STOP_PARK_ID,
            });
        }
        true
    }

    /// The platform is parked (or the run has none).
    pub fn platform_parked(&self) -> bool {
        self.cueing
            .as_ref()
            .is_none_or(|c| c.state() == PlatformState::Parked)
    }

    /// Schedules a command directly (offline scripts; intake uses the same path).
    pub fn schedule(&mut self, command: Command) {
        let tick = match command.when {
            When::Now => self.current,
            When::AtTick(t) => t,
        };
        if tick < self.current {
            self.reject(
                command,
                RejectReason::InThePast {
                    requested: tick,
                    now: self.current,
                },
            );
            return;
        }
        if tick > self.last_tick {
            self.reject(
                command,
                RejectReason::BeyondEnd {
                    requested: tick,
                    last: self.last_tick,
                },
            );
            return;
        }
        match self.pending.iter_mut().find(|p| p.is_none()) {
            Some(slot) => {
                *slot = Some(Pending { tick, command });
                self.emit(Event::Accepted { tick, command });
            }
            None => self.reject(
                command,
                RejectReason::PendingFull {
                    capacity: PENDING_CAPACITY,
                },
            ),
        }
    }

    fn take_intake(&mut self) {
        for _ in 0..MAX_INTAKE_PER_TICK {
            let Some(c) = self.intake.as_ref().and_then(|q| q.pop()) else {
                break;
            };
            // An output's report on its controller applies as it arrives,
            // never through the table of scheduled commands (which clients
            // can fill): a fault e-stops at this tick, whatever is pending.
            if let CommandKind::Output(_) = c.kind {
                self.apply(c);
                continue;
            }
            self.schedule(c);
        }
    }

    /// The next due command in (tick, kind, id) order, removed from the table.
    fn next_due(&mut self) -> Option<Command> {
        let now = self.current;
        let mut best: Option<usize> = None;
        for (i, p) in self.pending.iter().enumerate() {
            let Some(p) = p else { continue };
            if p.tick > now {
                continue;
            }
            let better = match best.and_then(|b| self.pending[b]) {
                None => true,
                Some(b) => {
                    (p.tick, p.command.kind, p.command.id) < (b.tick, b.command.kind, b.command.id)
                }
            };
            if better {
                best = Some(i);
            }
        }
        best.and_then(|i| self.pending[i].take()).map(|p| p.command)
    }

    /// Cancels pending fires due after this tick, and with `including_now`
    /// those due at this tick too.
    fn cancel_pending_fires(&mut self, including_now: bool) {
        let tick = self.current;
        for i in 0..PENDING_CAPACITY {
            if let Some(p) = self.pending[i]
                && p.command.kind.is_fire()
                && (including_now || p.tick > tick)
            {
                self.pending[i] = None;
                self.emit(Event::Cancelled {
                    tick,
                    command: p.command,
                });
            }
        }
    }

    /// Applies one command now, as recorded in a run log.
    fn apply(&mut self, command: Command) {
        let tick = self.current;
        let applied = match command.kind {
            CommandKind::Reset => {
                self.cancel_pending_fires(false);
                self.model.reset();
                true
            }
            CommandKind::Abort => {
                self.cancel_pending_fires(true);
                self.model.abort();
                true
            }
            CommandKind::Output(change) => match self.cueing.as_mut() {
                Some(c) => {
                    c.output(change);
                    true
                }
                None => {
                    self.reject(command, RejectReason::Platform(PlatformRefusal::NoPlatform));
                    false
                }
            },
            CommandKind::Engage | CommandKind::Park | CommandKind::EStop => {
                let pc = match command.kind {
                    CommandKind::Engage => PlatformCommand::Engage,
                    CommandKind::Park => PlatformCommand::Park,
                    _ => PlatformCommand::EStop,
                };
                match self
                    .cueing
                    .as_mut()
                    .map_or(Err(PlatformRefusal::NoPlatform), |c| c.command(pc))
                {
                    Ok(()) => true,
                    Err(r) => {
                        self.reject(command, RejectReason::Platform(r));
                        false
                    }
                }
            }
            CommandKind::Fire | CommandKind::FireLaid(_) => {
                // `Fire` is laying 0, the profile's (`Model::fire_laid`).
                let laying = match command.kind {
                    CommandKind::FireLaid(l) => l,
                    _ => 0,
                };
                match self.model.fire_laid(laying) {
                    Ok(()) => true,
                    Err(r) => {
                        self.reject(command, RejectReason::Model(r));
                        false
                    }
                }
            }
            CommandKind::SetIsolation(setting) => match self.model.set_isolation(&setting) {
                Ok(()) => true,
                Err(r) => {
                    self.reject(command, RejectReason::Model(r));
                    false
                }
            },
        };
        if applied {
            self.emit(Event::Applied(StampedCommand {
                tick,
                kind: command.kind,
                id: command.id,
            }));
        }
    }

    /// Records that ticks `self.current ..= next - 1` were not executed and
    /// moves on to `next` (skip policy). Reproduced offline from the log.
    pub fn drop_until(&mut self, next: u64) {
        if next > self.current {
            let count = next - self.current;
            self.stats.dropped += count;
            let first = self.current;
            self.emit(Event::Dropped { first, count });
            if let Some(c) = self.cueing.as_mut() {
                c.note_gap(count);
            }
            self.current = next;
            self.progress.store(next, Ordering::Release);
        }
    }

    /// The tick the executive will execute next.
    pub fn next_tick(&self) -> u64 {
        self.current
    }

    /// Executes the next tick: takes new commands, applies the due ones in
    /// order, steps the model, catches non-finite values, publishes the frame.
    /// `wall_time_ns` is stamped into the frame; `pacing_flags` are
    /// [`flags::LATE`] / [`flags::AFTER_DROP`] from the pacing layer.
    /// No allocation, no lock, no I/O.
    pub fn tick<S: FrameSink>(&mut self, wall_time_ns: i64, pacing_flags: u32, sink: &mut S) {
        self.take_intake();
        while let Some(c) = self.next_due() {
            self.apply(c);
        }
        self.step_and_publish(wall_time_ns, pacing_flags, sink);
    }

    /// Executes the next tick with the commands of a run log instead of the
    /// intake: `script` entries for this tick are applied in log order.
    fn tick_scripted<S: FrameSink>(
        &mut self,
        script: &[StampedCommand],
        cursor: &mut usize,
        wall_time_ns: i64,
        sink: &mut S,
    ) {
        while let Some(s) = script.get(*cursor).filter(|s| s.tick <= self.current) {
            *cursor += 1;
            self.apply(Command {
                kind: s.kind,
                when: When::Now,
                id: s.id,
            });
        }
        self.step_and_publish(wall_time_ns, 0, sink);
    }

    fn step_and_publish<S: FrameSink>(
        &mut self,
        wall_time_ns: i64,
        pacing_flags: u32,
        sink: &mut S,
    ) {
        let tick = self.current;
        self.model.step(&mut self.out);
        // Rounds that left their tube in this step, for their flights —
        // taken before a fault's reset forgets them; one whose state is not
        // finite cannot be flown and is left out (the fault event says why).
        while let Some(exit) = self.model.take_round_exit() {
            if exit.is_finite() {
                self.emit(Event::RoundExit { tick, exit });
            }
        }
        while let Some(stoppage) = self.model.take_stoppage() {
            self.emit(Event::Stoppage { tick, stoppage });
        }
        while let Some(strike) = self.model.take_stop_strike() {
            self.emit(Event::StopStruck { tick, strike });
        }
        while let Some(mechanism) = self.model.take_mechanism() {
            self.emit(Event::Mechanism { tick, mechanism });
        }
        let mut frame_flags = pacing_flags;
        let out_ok = self.out.is_finite();
        let valid = out_ok && self.model.state_is_finite();
        if !valid {
            let kind = if out_ok {
                FaultKind::NonFiniteState
            } else {
                FaultKind::NonFiniteOutput
            };
            self.stats.faults += 1;
            self.emit(Event::Fault { tick, kind });
            self.model.reset();
            self.out = ModelOutput {
                shot_index: self.out.shot_index,
                ..ModelOutput::default()
            };
            frame_flags |= flags::FAULT;
        }
        if self.out.firing_phase != 0 {
            frame_flags |= flags::LAUNCH_ACTIVE;
        }
        let (platform, parked) = match self.cueing.as_mut() {
            Some(c) => {
                let (p, f) = c.tick(
                    &self.out.truck,
                    &self.out.launcher,
                    self.out.shot_index,
                    valid,
                );
                frame_flags |= f;
                (p, c.take_parked())
            }
            None => (PlatformSetpoint::default(), None),
        };
        if let Some(report) = parked {
            self.emit(Event::Parked { tick, report });
        }
        let frame = MotionFrame {
            version: MOTION_FRAME_VERSION,
            flags: frame_flags,
            tick,
            sim_time_ns: tick * self.dt_ns,
            wall_time_ns,
            shot_index: self.out.shot_index,
            firing_phase: self.out.firing_phase,
            truck: self.out.truck,
            launcher: self.out.launcher,
            platform,
        };
        if !sink.publish(&frame) {
            self.stats.sink_overflows += 1;
        }
        self.stats.ticks += 1;
        self.current += 1;
        self.progress.store(self.current, Ordering::Release);
    }

    /// Runs ticks up to and including `last_tick` on a virtual clock as fast
    /// as the CPU allows, taking commands from the intake queue.
    /// `wall_time_ns` of frame k is `wall_origin_ns + k * dt_ns`.
    pub fn run_offline<S: FrameSink>(&mut self, wall_origin_ns: i64, sink: &mut S) {
        while self.current <= self.last_tick {
            let w = wall_origin_ns + (self.current * self.dt_ns) as i64;
            self.tick(w, 0, sink);
        }
    }

    /// Re-simulates a run log: its commands at their stamped ticks and its
    /// dropped ticks skipped, on a virtual clock. Gives the frames of the
    /// original run bit for bit (except `wall_time_ns` and pacing flags).
    pub fn replay_log<S: FrameSink>(&mut self, log: &RunLog, wall_origin_ns: i64, sink: &mut S) {
        let mut cursor = 0;
        let mut drops = log.drops.iter().peekable();
        while self.current <= self.last_tick {
            if let Some(&(_, count)) = drops.next_if(|d| d.0 == self.current) {
                self.drop_until(self.current + count);
                continue;
            }
            let w = wall_origin_ns + (self.current * self.dt_ns) as i64;
            self.tick_scripted(&log.commands, &mut cursor, w, sink);
        }
    }
}

/// What makes a run reproducible: the commands as they took effect and the
/// ticks that were dropped.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunLog {
    /// Applied commands in application order.
    pub commands: Vec<StampedCommand>,
    /// Dropped tick ranges as (first, count).
    pub drops: Vec<(u64, u64)>,
}

impl RunLog {
    /// Adds an event to the log if it belongs there.
    pub fn note(&mut self, e: &Event) {
        match *e {
            Event::Applied(s) => self.commands.push(s),
            Event::Dropped { first, count } => self.drops.push((first, count)),
            _ => {}
        }
    }
}
