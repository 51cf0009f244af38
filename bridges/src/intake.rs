//! Command intake: validates [`CommandRecord`]s from any transport, turns
//! them into executive [`Command`]s on the lock-free queue, and turns the
//! executive's [`Event`]s back into [`EventRecord`]s addressed to the sender.
//!
//! Runs on the control thread, never on the loop thread. What it checks, in
//! this order, each failure a `REJECTED` event naming the problem and counted:
//! 1. rate: at most [`IntakeConfig::rate_per_s`] commands per second with a
//!    burst of [`IntakeConfig::burst`] per sender (a token bucket for each of
//!    up to [`MAX_SENDER_BUCKETS`] senders, one shared by any further ones),
//!    so a flooding console does not lock out the others. Beyond that a
//!    command is rejected `RATE_LIMITED`; the first [`EVENTS_PER_FLOOD_WINDOW`] of a
//!    one-second window get an event each, the rest are counted and reported
//!    in one `FLOOD` event per window, so a flood cannot flood the event
//!    stream either;
//! 2. form: version, kind, timing, flags, reserved fields, program length;
//! 3. elevation: non-finite or outside [0°, 90°] is `BAD_ANGLE`; so is an
//!    elevation that differs from the one the running model is built for
//!    by more than [`IntakeConfig::elevation_tolerance_rad`] (the model's
//!    matrices depend on it; re-laying the launcher needs another profile);
//! 4. times: negative times, and programs longer than 600 s, are `BAD_TIME`;
//!    times before the current tick `IN_THE_PAST`; after the run's last tick
//!    `BEYOND_END` (for programs, the whole program is refused if any shot
//!    would be);
//! 5. programs: an unknown name is `UNKNOWN_PROGRAM`; a program is sent only
//!    if the queue has room for all its shots (`QUEUE_FULL`) and the
//!    executive's table of scheduled commands will have room for them
//!    (`PENDING_FULL`, counting every command sent and not yet applied,
//!    rejected or cancelled), so a program is never cut in half.
//!
//! Relative times (`NOW` programs, `AFTER`) start [`IntakeConfig::lead_ticks`]
//! after the tick the loop has reached, so every shot of a program lands on
//! the ticks its offsets say even though the control thread lags the loop.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use rt_core::command::{Command, CommandKind, CommandSender, Event, FaultKind, RejectReason, When};
use rt_core::executive::PENDING_CAPACITY;
use rt_core::time::{NS_PER_S, format_ns_as_s, tick_at_or_after};

use crate::wire::{
    COMMAND_RECORD_VERSION, CommandRecord, EventRecord, MAX_PROGRAM_SHOTS, command_flags,
    command_kind, event_kind, fault, parked, reason, timing,
};

/// Rate-limited rejections that get an event each per one-second window.
pub const EVENTS_PER_FLOOD_WINDOW: u64 = 20;
/// Longest inline program, first to last shot, ns (as for profile programs).
pub const MAX_PROGRAM_SPAN_NS: u64 = 600_000_000_000;
/// Senders with a rate bucket of their own.
pub const MAX_SENDER_BUCKETS: usize = 64;
/// In-flight commands remembered for addressing their events.
const MAX_INFLIGHT: usize = 4096;

/// A program the profile defines.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedProgram {
    /// Name.
    pub name: String,
    /// Shot times from its start, ns.
    pub offsets_ns: Vec<u64>,
    /// The model's laying it fires at (0: the profile's), and that laying's
    /// elevation when it has its own, rad.
    pub laying: u8,
    /// Elevation of its laying, if not the profile's, rad.
    pub elevation_rad: Option<f64>,
}

/// Limits and context of the intake.
#[derive(Clone, Debug)]
pub struct IntakeConfig {
    /// Tick length, ns.
    pub dt_ns: u64,
    /// The run's last tick.
    pub last_tick: u64,
    /// The profile's programs.
    pub programs: Vec<NamedProgram>,
    /// The launcher elevation the model is built for, rad.
    pub elevation_rad: f64,
    /// Largest accepted difference to it, rad.
    pub elevation_tolerance_rad: f64,
    /// Commands per second taken.
    pub rate_per_s: u32,
    /// Commands taken back to back.
    pub burst: u32,
    /// Ticks between the loop's progress and the start of a relative command.
    pub lead_ticks: u64,
    /// First executive command id the intake hands out (ids below are the
    /// driver's own, e.g. `--fire-at`).
    pub first_id: u64,
}

impl IntakeConfig {
    /// Defaults for a run: 1000 commands/s, burst 100, 0.5° elevation
    /// tolerance, relative commands start 5 ms (at least 2 ticks) ahead.
    pub fn new(dt_ns: u64, last_tick: u64, elevation_rad: f64) -> Self {
        Self {
            dt_ns,
            last_tick,
            programs: Vec::new(),
            elevation_rad,
            elevation_tolerance_rad: 0.5_f64.to_radians(),
            rate_per_s: 1000,
            burst: 100,
            lead_ticks: tick_at_or_after(5_000_000, dt_ns).max(2),
            first_id: 1,
        }
    }
}

/// Counters of the intake.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntakeStats {
    /// Records received.
    pub received: u64,
    /// Records passed to the executive (a program counts once).
    pub forwarded: u64,
    /// Records rejected here, for any reason (rate limits included).
    pub rejected: u64,
    /// Of those, rejected by the rate limit.
    pub rate_limited: u64,
}

/// Bucket key of senders beyond [`MAX_SENDER_BUCKETS`].
const SHARED_BUCKET: u64 = u64::MAX;

#[derive(Clone, Copy, Debug)]
struct Bucket {
    tokens: f64,
    last_ns: u64,
}

#[derive(Clone, Copy, Debug)]
struct Origin {
    sender: u64,
    request_id: u64,
    kind: u32,
    shot: u32,
    shots: u32,
}

/// The intake. See the module documentation.
pub struct Intake {
    cfg: IntakeConfig,
    tx: CommandSender,
    progress: Arc<AtomicU64>,
    next_id: u64,
    inflight: HashMap<u64, Origin>,
    /// The driver's own commands (ids below `first_id`) not yet final.
    own_pending: usize,
    buckets: HashMap<u64, Bucket>,
    window_start_ns: u64,
    window_limited: u64,
    stats: IntakeStats,
}

fn rejected(rec: &CommandRecord, tick: u64, code: u32, text: &str) -> EventRecord {
    let mut e = EventRecord {
        kind: event_kind::REJECTED,
        tick,
        sender: rec.sender,
        request_id: rec.request_id,
        command_kind: rec.kind,
        reason: code,
        shots: 1,
        ..EventRecord::default()
    };
    e.set_text(text);
    e
}

impl Intake {
    /// An intake feeding `tx`; `progress` is the executive's next tick.
    pub fn new(cfg: IntakeConfig, tx: CommandSender, progress: Arc<AtomicU64>) -> Self {
        Self {
            next_id: cfg.first_id,
            own_pending: cfg.first_id.saturating_sub(1) as usize,
            cfg,
            tx,
            progress,
            inflight: HashMap::new(),
            buckets: HashMap::new(),
            window_start_ns: 0,
            window_limited: 0,
            stats: IntakeStats::default(),
        }
    }

    /// Counters so far.
    pub fn stats(&self) -> IntakeStats {
        self.stats
    }

    /// The tick length, ns.
    pub fn dt_ns(&self) -> u64 {
        self.cfg.dt_ns
    }

    /// The next tick the loop will execute.
    pub fn now_tick(&self) -> u64 {
        self.progress.load(Ordering::Relaxed)
    }

    /// Rejects a record because the driver is stopping: counted, and through
    /// the same rate limit and flood summary as any other rejection.
    pub fn reject_stopping(
        &mut self,
        rec: &CommandRecord,
        now_ns: u64,
        out: &mut impl FnMut(EventRecord),
    ) {
        self.stats.received += 1;
        self.stats.rejected += 1;
        let now_tick = self.now_tick();
        if !self.take_token(rec.sender, now_ns) {
            self.stats.rate_limited += 1;
            self.window_limited += 1;
            if self.window_limited > EVENTS_PER_FLOOD_WINDOW {
                return;
            }
        }
        out(rejected(
            rec,
            now_tick,
            reason::STOPPING,
            "the driver is stopping",
        ));
    }

    /// The tick of sim time `ns` (rounded up to a tick boundary).
    fn tick_of(&self, ns: u64) -> u64 {
        tick_at_or_after(ns, self.cfg.dt_ns)
    }

    fn take_token(&mut self, sender: u64, now_ns: u64) -> bool {
        if !self.buckets.contains_key(&sender) && self.buckets.len() >= MAX_SENDER_BUCKETS {
            // A bucket idle long enough to be full again holds nothing: forget it.
            let full_after_ns = (self.cfg.burst as u64).saturating_mul(1_000_000_000)
                / (self.cfg.rate_per_s as u64).max(1);
            self.buckets.retain(|&k, b| {
                k == SHARED_BUCKET || now_ns.saturating_sub(b.last_ns) < full_after_ns
            });
        }
        let key = if self.buckets.contains_key(&sender) || self.buckets.len() < MAX_SENDER_BUCKETS {
            sender
        } else {
            SHARED_BUCKET
        };
        let (rate, burst) = (self.cfg.rate_per_s as f64, self.cfg.burst as f64);
        let b = self.buckets.entry(key).or_insert(Bucket {
            tokens: burst,
            last_ns: now_ns,
        });
        let elapsed = now_ns.saturating_sub(b.last_ns);
        b.last_ns = now_ns;
        b.tokens = (b.tokens + elapsed as f64 * rate / 1e9).min(burst);
        if b.tokens >= 1.0 {
            b.tokens -= 1.0;
            true
        } else {
            false
        }
    }

    /// Emits the flood summary of the window that ended, if any. Call
    /// regularly (the control thread does every iteration).
    pub fn poll(&mut self, now_ns: u64, out: &mut impl FnMut(EventRecord)) {
        if now_ns.saturating_sub(self.window_start_ns) < NS_PER_S {
            return;
        }
        if self.window_limited > EVENTS_PER_FLOOD_WINDOW {
            let silent = self.window_limited - EVENTS_PER_FLOOD_WINDOW;
            let mut e = EventRecord {
                kind: event_kind::FLOOD,
                tick: self.progress.load(Ordering::Relaxed),
                reason: reason::RATE_LIMITED,
                count: silent,
                ..EventRecord::default()
            };
            e.set_text(&format!(
                "{silent} more commands rejected in the last {} without an event each: \
                 more than {}/s (burst {}) arrived",
                format_ns_as_s(now_ns - self.window_start_ns),
                self.cfg.rate_per_s,
                self.cfg.burst
            ));
            out(e);
        }
        self.window_start_ns = now_ns;
        self.window_limited = 0;
    }

    /// Takes one record received at monotonic time `now_ns`. Immediate
    /// rejections go to `out`; accepted commands produce their events later,
    /// through [`Intake::translate`].
    pub fn submit(&mut self, rec: &CommandRecord, now_ns: u64, out: &mut impl FnMut(EventRecord)) {
        self.stats.received += 1;
        let now_tick = self.progress.load(Ordering::Relaxed);
        if !self.take_token(rec.sender, now_ns) {
            self.stats.rejected += 1;
            self.stats.rate_limited += 1;
            self.window_limited += 1;
            if self.window_limited <= EVENTS_PER_FLOOD_WINDOW {
                out(rejected(
                    rec,
                    now_tick,
                    reason::RATE_LIMITED,
                    &format!(
                        "rate limit: more than {} commands/s (burst {})",
                        self.cfg.rate_per_s, self.cfg.burst
                    ),
                ));
            }
            return;
        }
        match self.check_and_send(rec, now_tick) {
            Ok(()) => self.stats.forwarded += 1,
            Err((code, text)) => {
                self.stats.rejected += 1;
                out(rejected(rec, now_tick, code, &text));
            }
        }
    }

    fn check_and_send(&mut self, rec: &CommandRecord, now_tick: u64) -> Result<(), (u32, String)> {
        let malformed = |t: String| (reason::MALFORMED, t);
        if rec.version != COMMAND_RECORD_VERSION {
            return Err(malformed(format!(
                "command record version {} (this driver speaks {COMMAND_RECORD_VERSION})",
                rec.version
            )));
        }
        let kind = match (crate::wire::command_kind_of(rec.kind), rec.kind) {
            (Some(kind), _) => kind,
            (None, command_kind::PAUSE | command_kind::RESUME | command_kind::STEP) => {
                return Err(malformed(format!(
                    "{} applies to `launchsim replay`, not to a live run",
                    crate::wire::command_kind_name(rec.kind)
                )));
            }
            (None, k) => return Err(malformed(format!("unknown command kind {k}"))),
        };
        if rec.flags & !command_flags::HAS_ELEVATION != 0 {
            return Err(malformed(format!("unknown flags {:#x}", rec.flags)));
        }
        if rec.reserved != 0 {
            return Err(malformed("reserved field is not zero".into()));
        }
        // A profile program with its own laying fires at it.
        let program = (rec.kind == command_kind::PROGRAM)
            .then(|| rec.program_name().ok())
            .flatten()
            .and_then(|name| self.cfg.programs.iter().find(|p| p.name == name));
        let kind = match (kind, program) {
            (CommandKind::Fire, Some(p)) if p.laying > 0 => CommandKind::FireLaid(p.laying),
            (k, _) => k,
        };
        if rec.flags & command_flags::HAS_ELEVATION != 0 {
            let laid = program
                .and_then(|p| p.elevation_rad)
                .unwrap_or(self.cfg.elevation_rad);
            self.check_elevation(rec.elevation_rad, laid)?;
        }
        // The start tick: None = at the next tick the executive reaches.
        let start: Option<u64> = match rec.timing {
            timing::NOW => None,
            timing::AT | timing::AFTER if rec.time_ns < 0 => {
                return Err((
                    reason::BAD_TIME,
                    format!("negative time {} ns", rec.time_ns),
                ));
            }
            timing::AT => {
                let t = self.tick_of(rec.time_ns as u64);
                if t < now_tick {
                    return Err((
                        reason::IN_THE_PAST,
                        format!(
                            "{} is in the past (the run is at {})",
                            format_ns_as_s(rec.time_ns as u64),
                            format_ns_as_s(now_tick * self.cfg.dt_ns)
                        ),
                    ));
                }
                Some(t)
            }
            timing::AFTER => Some(
                now_tick
                    .saturating_add(self.cfg.lead_ticks)
                    .saturating_add(self.tick_of(rec.time_ns as u64)),
            ),
            t => return Err(malformed(format!("unknown timing {t}"))),
        };
        let ticks: Vec<u64> = if rec.kind == command_kind::PROGRAM {
            let offsets = self.program_offsets(rec)?;
            let base = start.unwrap_or(now_tick.saturating_add(self.cfg.lead_ticks));
            offsets
                .iter()
                .map(|&o| base.saturating_add(self.tick_of(o)))
                .collect()
        } else {
            if rec.shot_count != 0 {
                return Err(malformed(format!(
                    "a {} command carries no shots (shot_count {})",
                    crate::wire::command_kind_name(rec.kind),
                    rec.shot_count
                )));
            }
            match start {
                None => Vec::new(),
                Some(t) => vec![t],
            }
        };
        if let Some(&last) = ticks.iter().max()
            && last > self.cfg.last_tick
        {
            return Err((
                reason::BEYOND_END,
                format!(
                    "{} is after the run's end at {}",
                    format_ns_as_s(last.saturating_mul(self.cfg.dt_ns)),
                    format_ns_as_s(self.cfg.last_tick.saturating_mul(self.cfg.dt_ns))
                ),
            ));
        }
        let n = ticks.len().max(1);
        let scheduled = self.inflight.len() + self.own_pending;
        if scheduled + n > PENDING_CAPACITY {
            return Err((
                reason::PENDING_FULL,
                format!(
                    "{n} more command(s) would exceed the {PENDING_CAPACITY} the driver schedules at once ({scheduled} waiting)"
                ),
            ));
        }
        if self.tx.free_slots() < n {
            return Err((
                reason::QUEUE_FULL,
                format!("the command queue has no room for {n} command(s)"),
            ));
        }
        if self.inflight.len() + n > MAX_INFLIGHT {
            // Events of old commands were lost (event handoff overflow):
            // forget the oldest half rather than grow.
            let cut = self.next_id.saturating_sub(MAX_INFLIGHT as u64 / 2);
            self.inflight.retain(|&id, _| id >= cut);
        }
        let shots = n as u32;
        let whens: Vec<When> = if ticks.is_empty() {
            vec![When::Now]
        } else {
            ticks.into_iter().map(When::AtTick).collect()
        };
        for (shot, when) in whens.into_iter().enumerate() {
            let id = self.next_id;
            self.next_id += 1;
            self.inflight.insert(
                id,
                Origin {
                    sender: rec.sender,
                    request_id: rec.request_id,
                    kind: rec.kind,
                    shot: shot as u32,
                    shots,
                },
            );
            // Room was checked and this thread is the only sender after start.
            if self.tx.send(Command { kind, when, id }).is_err() {
                self.inflight.remove(&id);
                return Err((reason::QUEUE_FULL, "the command queue is full".into()));
            }
        }
        Ok(())
    }

    fn check_elevation(&self, rad: f64, laid: f64) -> Result<(), (u32, String)> {
        if !rad.is_finite() {
            return Err((reason::BAD_ANGLE, format!("elevation is {rad}")));
        }
        if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&rad) {
            return Err((
                reason::BAD_ANGLE,
                format!("elevation {:.2}° outside [0°, 90°]", rad.to_degrees()),
            ));
        }
        if (rad - laid).abs() > self.cfg.elevation_tolerance_rad {
            return Err((
                reason::BAD_ANGLE,
                format!(
                    "elevation {:.2}°: the launcher is laid at {:.2}° for this command (profile programs carry their layings)",
                    rad.to_degrees(),
                    laid.to_degrees()
                ),
            ));
        }
        Ok(())
    }

    fn program_offsets(&self, rec: &CommandRecord) -> Result<Vec<u64>, (u32, String)> {
        let name = rec
            .program_name()
            .map_err(|_| (reason::MALFORMED, "program name is not UTF-8".to_string()))?;
        if !name.is_empty() {
            if rec.shot_count != 0 {
                return Err((
                    reason::MALFORMED,
                    "both a program name and inline shots".into(),
                ));
            }
            return match self.cfg.programs.iter().find(|p| p.name == name) {
                Some(p) => Ok(p.offsets_ns.clone()),
                None => {
                    let known: Vec<&str> =
                        self.cfg.programs.iter().map(|p| p.name.as_str()).collect();
                    Err((
                        reason::UNKNOWN_PROGRAM,
                        format!(
                            "unknown program '{name}' (this profile has: {})",
                            if known.is_empty() {
                                "none".to_string()
                            } else {
                                known.join(", ")
                            }
                        ),
                    ))
                }
            };
        }
        let n = rec.shot_count as usize;
        if n == 0 || n > MAX_PROGRAM_SHOTS {
            return Err((
                reason::MALFORMED,
                format!("program of {n} shots (1 to {MAX_PROGRAM_SHOTS})"),
            ));
        }
        let mut out = Vec::with_capacity(n);
        for (i, &o) in rec.shot_offsets_ns[..n].iter().enumerate() {
            if o < 0 {
                return Err((
                    reason::BAD_TIME,
                    format!("shot {i} at negative time {o} ns"),
                ));
            }
            if out.last().is_some_and(|&l| (o as u64) < l) {
                return Err((
                    reason::BAD_TIME,
                    format!("shot {i} is before shot {}", i - 1),
                ));
            }
            out.push(o as u64);
        }
        if out[n - 1] - out[0] > MAX_PROGRAM_SPAN_NS {
            return Err((
                reason::BAD_TIME,
                format!(
                    "program lasts {} (at most {})",
                    format_ns_as_s(out[n - 1] - out[0]),
                    format_ns_as_s(MAX_PROGRAM_SPAN_NS)
                ),
            ));
        }
        Ok(out)
    }

    /// The event record of an executive event, addressed to the command's
    /// sender. Final events (applied, rejected, cancelled) forget the command.
    pub fn translate(&mut self, e: &Event) -> EventRecord {
        let mut r = EventRecord::default();
        let mut address = |r: &mut EventRecord, c: &Command, last: bool| {
            let o = if last {
                let o = self.inflight.remove(&c.id);
                if o.is_none() && c.id < self.cfg.first_id {
                    self.own_pending = self.own_pending.saturating_sub(1);
                }
                o
            } else {
                self.inflight.get(&c.id).copied()
            };
            match o {
                Some(o) => {
                    r.sender = o.sender;
                    r.request_id = o.request_id;
                    r.command_kind = o.kind;
                    r.shot = o.shot;
                    r.shots = o.shots;
                }
                None => {
                    // The driver's own commands (--fire-at): sender 0, its id.
                    r.request_id = c.id;
                    r.command_kind = crate::wire::command_kind_code(c.kind);
                    r.shots = 1;
                }
            }
        };
        let dt = self.cfg.dt_ns;
        let at = |t: u64| format_ns_as_s(t * dt);
        match *e {
            Event::Accepted { tick, command } => {
                r.kind = event_kind::ACCEPTED;
                r.tick = tick;
                address(&mut r, &command, false);
                r.set_text(&format!(
                    "{} scheduled for {} (tick {tick})",
                    command.kind,
                    at(tick)
                ));
            }
            Event::Applied(s) => {
                r.kind = event_kind::APPLIED;
                r.tick = s.tick;
                let c = Command {
                    kind: s.kind,
                    when: When::AtTick(s.tick),
                    id: s.id,
                };
                address(&mut r, &c, true);
                if let CommandKind::FireLaid(l) = s.kind {
                    // The laying of the launch, for the run log (resim).
                    r.count = l as u64;
                }
                let what = match s.kind {
                    CommandKind::Fire | CommandKind::FireLaid(_) => "launch",
                    CommandKind::Abort => "abort",
                    CommandKind::Reset => "reset",
                    CommandKind::Engage => "platform engage",
                    CommandKind::Park => "platform park",
                    CommandKind::EStop => "platform e-stop",
                };
                r.set_text(&format!("{what} at {} (tick {})", at(s.tick), s.tick));
            }
            Event::Rejected {
                tick,
                command,
                reason: why,
            } => {
                r.kind = event_kind::REJECTED;
                r.tick = tick;
                r.reason = match why {
                    RejectReason::InThePast { .. } => reason::IN_THE_PAST,
                    RejectReason::BeyondEnd { .. } => reason::BEYOND_END,
                    RejectReason::PendingFull { .. } => reason::PENDING_FULL,
                    RejectReason::Model(_) => reason::MODEL_REFUSED,
                    RejectReason::Platform(_) => reason::PLATFORM_REFUSED,
                };
                address(&mut r, &command, true);
                r.set_text(&why.to_string());
            }
            Event::Cancelled { tick, command } => {
                r.kind = event_kind::CANCELLED;
                r.tick = tick;
                address(&mut r, &command, true);
                r.set_text(&format!(
                    "{} cancelled at {} by abort or reset",
                    command.kind,
                    at(tick)
                ));
            }
            Event::Fault { tick, kind } => {
                r.kind = event_kind::FAULT;
                r.tick = tick;
                r.reason = match kind {
                    FaultKind::NonFiniteOutput => fault::NON_FINITE_OUTPUT,
                    FaultKind::NonFiniteState => fault::NON_FINITE_STATE,
                };
                r.set_text(&format!("{kind:?} at {}: model reset to rest", at(tick)));
            }
            Event::Dropped { first, count } => {
                r.kind = event_kind::DROPPED;
                r.tick = first;
                r.count = count;
                r.set_text(&format!("{count} tick(s) dropped from {}", at(first)));
            }
            Event::RoundExit { tick, exit } => r = round_exit_record(tick, dt, &exit),
            Event::Parked { tick, report } => {
                use rt_core::cueing::StopCause;
                r.kind = event_kind::PARKED;
                r.tick = tick;
                r.count = report.ticks;
                (r.reason, r.command_kind) = match report.cause {
                    StopCause::Park => (parked::PARK, command_kind::PARK),
                    StopCause::EStop => (parked::ESTOP, command_kind::ESTOP),
                    StopCause::Watchdog => (parked::WATCHDOG, 0),
                    StopCause::PlanRefused => (parked::ENGAGE_REFUSED, 0),
                };
                r.set_text(&format!(
                    "platform parked at {}: {} took {} (bound {})",
                    at(tick),
                    report.cause.name(),
                    format_ns_as_s(report.ticks * dt),
                    format_ns_as_s(report.bound_ticks * dt)
                ));
            }
        }
        r.sim_time_ns = r.tick * dt;
        r
    }
}

fn round_fields(tick: u64, dt_ns: u64, e: &rt_core::model::RoundExit) -> EventRecord {
    EventRecord {
        tick,
        shot: e.round,
        shots: 1,
        tube: e.tube,
        elevation_rad: e.elevation_rad,
        traverse_rad: e.traverse_rad,
        sim_time_ns: tick * dt_ns,
        ..EventRecord::default()
    }
}

/// The `ROUND_EXIT` event of a round that left its tube in `tick`.
pub fn round_exit_record(tick: u64, dt_ns: u64, e: &rt_core::model::RoundExit) -> EventRecord {
    let mut r = round_fields(tick, dt_ns, e);
    r.kind = event_kind::ROUND_EXIT;
    r.set_text(&format!(
        "round {} left tube {} at {}: elevation {:.3}°, traverse {:.3}°",
        e.round,
        e.tube,
        format_ns_as_s(tick * dt_ns + e.offset_ns),
        e.elevation_rad.to_degrees(),
        e.traverse_rad.to_degrees()
    ));
    r
}

/// The `ROUND_IMPACT` event of a flown round (`tick`: its exit's).
pub fn round_impact_record(tick: u64, dt_ns: u64, i: &rt_core::model::RoundImpact) -> EventRecord {
    let mut r = round_fields(tick, dt_ns, &i.exit);
    r.kind = event_kind::ROUND_IMPACT;
    r.range_m = i.range_m;
    r.deviation_m = i.deviation_m;
    r.time_of_flight_s = i.time_of_flight_s;
    let side = if i.deviation_m < 0.0 { "left" } else { "right" };
    r.set_text(&format!(
        "round {} (tube {}): range {:.1} m, {:.1} m {side}, {:.1} s flight",
        i.exit.round,
        i.exit.tube,
        i.range_m,
        i.deviation_m.abs(),
        i.time_of_flight_s
    ));
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::timing;
    use rt_core::command::command_queue;

    fn intake(cap: usize) -> (Intake, rt_core::command::CommandReceiver, Arc<AtomicU64>) {
        let (tx, rx) = command_queue(cap);
        let progress = Arc::new(AtomicU64::new(100));
        let mut cfg = IntakeConfig::new(1_000_000, 10_000, 30f64.to_radians());
        cfg.programs.push(NamedProgram {
            name: "pair".into(),
            offsets_ns: vec![0, 1_500_000_000],
            laying: 0,
            elevation_rad: None,
        });
        (Intake::new(cfg, tx, progress.clone()), rx, progress)
    }

    fn submit(i: &mut Intake, r: &CommandRecord, now: u64) -> Vec<EventRecord> {
        let mut v = Vec::new();
        i.submit(r, now, &mut |e| v.push(e));
        v
    }

    /// What the executive would report: every queued command applied.
    fn apply_all(i: &mut Intake, rx: &rt_core::command::CommandReceiver) {
        while let Some(c) = rx.pop() {
            i.translate(&Event::Applied(rt_core::command::StampedCommand {
                tick: 0,
                kind: c.kind,
                id: c.id,
            }));
        }
    }

    #[test]
    fn a_fire_at_a_time_becomes_a_command_at_its_tick() {
        let (mut i, rx, _) = intake(16);
        let r = CommandRecord::new(command_kind::FIRE, 7, 1, timing::AT, 2_000_000_000);
        assert!(submit(&mut i, &r, 0).is_empty());
        let c = rx.pop().expect("queued");
        assert_eq!(c.when, When::AtTick(2000));
        assert_eq!(c.kind, CommandKind::Fire);
        let e = i.translate(&Event::Accepted {
            tick: 2000,
            command: c,
        });
        assert_eq!(
            (e.kind, e.sender, e.request_id, e.tick),
            (event_kind::ACCEPTED, 7, 1, 2000)
        );
    }

    #[test]
    fn bad_records_are_rejected_with_the_reason() {
        let (mut i, rx, _) = intake(16);
        let mut cases = vec![
            (
                CommandRecord::new(command_kind::FIRE, 1, 1, timing::AT, -5),
                reason::BAD_TIME,
            ),
            (
                CommandRecord::new(command_kind::FIRE, 1, 2, timing::AT, 50_000_000),
                reason::IN_THE_PAST,
            ),
            (
                CommandRecord::new(command_kind::FIRE, 1, 3, timing::AT, 20_000_000_000),
                reason::BEYOND_END,
            ),
            (
                CommandRecord::new(99, 1, 4, timing::NOW, 0),
                reason::MALFORMED,
            ),
        ];
        let mut nan = CommandRecord::new(command_kind::FIRE, 1, 5, timing::NOW, 0);
        nan.flags = command_flags::HAS_ELEVATION;
        nan.elevation_rad = f64::NAN;
        cases.push((nan, reason::BAD_ANGLE));
        let mut other = nan;
        other.request_id = 6;
        other.elevation_rad = 45f64.to_radians();
        cases.push((other, reason::BAD_ANGLE));
        let mut unknown = CommandRecord::new(command_kind::PROGRAM, 1, 7, timing::NOW, 0);
        unknown.set_program_name("salvo-99");
        cases.push((unknown, reason::UNKNOWN_PROGRAM));
        let mut v1 = CommandRecord::new(command_kind::FIRE, 1, 8, timing::NOW, 0);
        v1.version = 2;
        cases.push((v1, reason::MALFORMED));
        for (k, (r, want)) in cases.iter().enumerate() {
            let ev = submit(&mut i, r, k as u64);
            assert_eq!(ev.len(), 1, "case {k}");
            assert_eq!(ev[0].kind, event_kind::REJECTED, "case {k}");
            assert_eq!(ev[0].reason, *want, "case {k}: {}", ev[0].text());
            assert_eq!(ev[0].request_id, r.request_id);
        }
        assert!(rx.pop().is_none());
        assert_eq!(i.stats().rejected, cases.len() as u64);
        let ev = submit(&mut i, &unknown, 100);
        assert!(ev[0].text().contains("pair"), "{}", ev[0].text());
    }

    #[test]
    fn a_named_program_becomes_one_fire_per_shot_after_the_lead() {
        let (mut i, rx, _) = intake(16);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 9, timing::NOW, 0);
        r.set_program_name("pair");
        assert!(submit(&mut i, &r, 0).is_empty());
        let lead = i.cfg.lead_ticks;
        assert_eq!(rx.pop().map(|c| c.when), Some(When::AtTick(100 + lead)));
        assert_eq!(
            rx.pop().map(|c| c.when),
            Some(When::AtTick(100 + lead + 1500))
        );
        assert!(rx.pop().is_none());
    }

    #[test]
    fn a_program_with_its_own_laying_fires_at_it_and_checks_its_elevation() {
        let (tx, rx) = command_queue(16);
        let mut cfg = IntakeConfig::new(1_000_000, 10_000, 25f64.to_radians());
        cfg.programs.push(NamedProgram {
            name: "far".into(),
            offsets_ns: vec![0, 500_000_000],
            laying: 2,
            elevation_rad: Some(45f64.to_radians()),
        });
        let mut i = Intake::new(cfg, tx, Arc::new(AtomicU64::new(0)));
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 9, timing::NOW, 0);
        r.set_program_name("far");
        r.flags |= command_flags::HAS_ELEVATION;
        // The sender believes the profile's 25°: not this program's laying.
        r.elevation_rad = 25f64.to_radians();
        let e = submit(&mut i, &r, 0);
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].reason, reason::BAD_ANGLE);
        assert!(e[0].text().contains("laid at 45.00°"), "{}", e[0].text());
        r.elevation_rad = 45f64.to_radians();
        assert!(submit(&mut i, &r, 0).is_empty());
        let kinds: Vec<CommandKind> = std::iter::from_fn(|| rx.pop()).map(|c| c.kind).collect();
        assert_eq!(kinds, [CommandKind::FireLaid(2); 2]);
        // Applied, the laying goes into the event (for the run log).
        let a = i.translate(&Event::Applied(rt_core::command::StampedCommand {
            tick: 5,
            kind: CommandKind::FireLaid(2),
            id: 1,
        }));
        assert_eq!(
            (a.kind, a.command_kind, a.count),
            (event_kind::APPLIED, command_kind::PROGRAM, 2)
        );
    }

    #[test]
    fn a_program_that_does_not_fit_the_queue_is_refused_whole() {
        let (mut i, rx, _) = intake(1);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 9, timing::NOW, 0);
        r.set_program_name("pair");
        let ev = submit(&mut i, &r, 0);
        assert_eq!(ev[0].reason, reason::QUEUE_FULL);
        assert!(rx.pop().is_none());
    }

    #[test]
    fn programs_that_would_overfill_the_schedule_are_refused_whole() {
        let (mut i, rx, _) = intake(1000);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 1, timing::AT, 5_000_000_000);
        r.shot_count = 40;
        for (k, o) in r.shot_offsets_ns.iter_mut().enumerate() {
            *o = k as i64 * 1_000_000;
        }
        assert!(submit(&mut i, &r, 0).is_empty());
        r.request_id = 2;
        let ev = submit(&mut i, &r, 1);
        assert_eq!(ev.len(), 1);
        assert_eq!(ev[0].reason, reason::PENDING_FULL, "{}", ev[0].text());
        let mut queued = 0;
        while rx.pop().is_some() {
            queued += 1;
        }
        assert_eq!(queued, 40, "only the first program");
    }

    #[test]
    fn huge_times_are_refused_without_overflow() {
        let (mut i, _rx, _) = intake(16);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 1, timing::AT, i64::MAX);
        r.shot_count = 2;
        r.shot_offsets_ns[1] = i64::MAX;
        let ev = submit(&mut i, &r, 0);
        assert_eq!(ev[0].reason, reason::BAD_TIME, "{}", ev[0].text());
        let far = CommandRecord::new(command_kind::FIRE, 3, 2, timing::AT, i64::MAX);
        let ev = submit(&mut i, &far, 1);
        assert_eq!(ev[0].reason, reason::BEYOND_END, "{}", ev[0].text());
        let after = CommandRecord::new(command_kind::FIRE, 3, 3, timing::AFTER, i64::MAX);
        let ev = submit(&mut i, &after, 2);
        assert_eq!(ev[0].reason, reason::BEYOND_END, "{}", ev[0].text());
    }

    #[test]
    fn idle_senders_give_their_rate_bucket_back() {
        let (mut i, rx, _) = intake(100_000);
        // 64 one-shot senders, then a flooder, then a new operator later.
        for s in 0..MAX_SENDER_BUCKETS as u64 {
            let r = CommandRecord::new(command_kind::ABORT, 1000 + s, 1, timing::NOW, 0);
            assert!(submit(&mut i, &r, s).is_empty());
            apply_all(&mut i, &rx);
        }
        let t = 2_000_000_000;
        for k in 0..1000 {
            let r = CommandRecord::new(command_kind::ABORT, 7, k, timing::NOW, 0);
            submit(&mut i, &r, t + k);
            apply_all(&mut i, &rx);
        }
        let op = CommandRecord::new(command_kind::ABORT, 99, 1, timing::NOW, 0);
        assert!(
            submit(&mut i, &op, t + 2_000).is_empty(),
            "the operator gets through"
        );
        while rx.pop().is_some() {}
    }

    #[test]
    fn a_flood_is_rate_limited_and_summarised() {
        let (mut i, rx, _) = intake(100_000);
        let r = CommandRecord::new(command_kind::ABORT, 1, 1, timing::NOW, 0);
        let mut events = Vec::new();
        // 10 000 commands within 10 ms.
        for k in 0..10_000u64 {
            i.submit(&r, k * 1_000, &mut |e| events.push(e));
            apply_all(&mut i, &rx);
        }
        i.poll(2_000_000_000, &mut |e| events.push(e));
        let s = i.stats();
        assert_eq!(s.received, 10_000);
        // Burst 100 plus 1000/s over 10 ms = 10 more.
        assert!((100..=111).contains(&s.forwarded), "{s:?}");
        assert_eq!(s.rate_limited, 10_000 - s.forwarded);
        let individual = events
            .iter()
            .filter(|e| e.kind == event_kind::REJECTED)
            .count() as u64;
        assert_eq!(individual, EVENTS_PER_FLOOD_WINDOW);
        let flood: Vec<_> = events
            .iter()
            .filter(|e| e.kind == event_kind::FLOOD)
            .collect();
        assert_eq!(flood.len(), 1);
        assert_eq!(flood[0].count + individual, s.rate_limited);
        // Another sender is not locked out by the flood.
        let other = CommandRecord::new(command_kind::ABORT, 2, 1, timing::NOW, 0);
        assert!(submit(&mut i, &other, 2_000_000_001).is_empty());
        assert_eq!(i.stats().forwarded, s.forwarded + 1);
    }
}
