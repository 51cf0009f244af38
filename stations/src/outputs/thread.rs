//! One output's thread: frames in from the loop through a bounded handoff,
//! sampled at the output's rate ([`super::sample`]), encoded, sent; the
//! controller's answers read; its health reported to the executive as
//! `CommandKind::Output` commands and to `/diagnostics`.
//!
//! Pacing: before the loop's first frame a Moog is sent its sequence's
//! packets on the thread's own clock (it connects, and answers idle, before
//! the loop starts). Then the thread polls every eighth of a period (0.5 to 2 ms) and sends
//! each sample as soon as the frame after its instant is there, so the
//! packets leave at the loop's paced rate, a sample each, in order (never
//! two samples merged, never one skipped: a controller that interpolates
//! sees the gate's motion). After the loop has ended it keeps the rate on
//! its own clock while the controller parks (Moog: `PARK` until idle, at
//! most `park_timeout`), then stops.
//!
//! It never touches the loop: a slow or absent controller only fills this
//! thread's own handoff (the loop counts what it could not take), and a
//! full command queue is retried at the next poll (counted).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use bridges::diag::{OutputBoard, OutputStatus};
use rt_core::command::{Command, CommandKind, CommandSender, Handoff, When};
use rt_core::cueing::{Geometry, OutputCause, OutputChange, OutputHealth, PlatformState};
use rt_core::frame::MotionFrame;

use super::link::Link;
use super::moog;
use super::moog_fsm::{MoogFsm, Phase};
use super::motion4sim::{self, PositionValues};
use super::sample::{Sample, Sampler};
use super::spec::{OutputError, OutputSpec, Protocol};
use super::template::Values;

/// Frames the handoff holds: 8 s at 1 kHz (the thread takes them every
/// millisecond; only a thread stopped that long loses frames, and that is a
/// fault).
pub const OUTPUT_HANDOFF: usize = 8192;

pub use rt_core::cueing::interlock::command_id;

/// What an output did, for the run's summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OutputReport {
    /// `NAME (KIND → WHERE)`.
    pub name: String,
    /// Packets sent.
    pub sent: u64,
    /// Sends that failed.
    pub send_failures: u64,
    /// Samples taken from the loop's frames.
    pub samples: u64,
    /// Most samples sent at one poll (1 when the thread keeps up).
    pub max_batch: u64,
    /// Valid and malformed answers (Moog).
    pub answers: (u64, u64),
    /// Faults reported.
    pub faults: u64,
    /// Health reports the command queue could not take at once (retried).
    pub reports_retried: u64,
    /// Every health change, in order: (health, cause).
    pub changes: Vec<(OutputHealth, OutputCause)>,
    /// The controller was down (idle, or no answers to wait for) when the
    /// thread stopped.
    pub settled: bool,
    /// Packets sent after the loop ended (the park on exit).
    pub sent_after_loop: u64,
    /// Frames lost before the thread took them.
    pub frames_lost: u64,
    /// Samples not sent because they were not finite.
    pub not_finite: u64,
    /// A controller with answers (Moog) never answered.
    pub never_answered: bool,
}

/// A running output.
pub struct OutputThread {
    handle: JoinHandle<OutputReport>,
    loop_done: Arc<AtomicBool>,
}

impl OutputThread {
    /// Tells the thread the loop has ended; it parks the controller (at
    /// most the park timeout) and stops. Err if it panicked.
    pub fn finish(self) -> std::thread::Result<OutputReport> {
        self.loop_done.store(true, Ordering::Release);
        self.handle.thread().unpark();
        self.handle.join()
    }
}

/// One output's start: its spec, the platform's geometry (actuator lengths
/// of the samples), its index, where to send health reports.
pub struct OutputStart {
    /// What to run.
    pub spec: OutputSpec,
    /// The platform's geometry.
    pub geometry: Geometry,
    /// Index in the run (its interlock bit).
    pub index: u8,
    /// The executive's command queue.
    pub commands: CommandSender,
    /// The loop's tick, s.
    pub dt_s: f64,
    /// Actuator stroke (min, max), m (Direct mode and templates).
    pub stroke_m: (f64, f64),
    /// The platform's DOF ranges (min, max) in DOF order (templates).
    pub ranges: [(f64, f64); 6],
}

/// A started output: its thread, its frames' handoff, its status board.
pub type Started = (OutputThread, Arc<Handoff<MotionFrame>>, Arc<OutputBoard>);

/// Opens the link and starts the thread. A Moog output first reports
/// itself waiting (engage refused until the controller answers idle); the
/// others report ready. Returns the thread, the frames' handoff and the
/// status board.
pub fn spawn(start: OutputStart) -> Result<Started, OutputError> {
    let link = Link::open(&start.spec)?;
    let frames = Handoff::new(OUTPUT_HANDOFF);
    let board = Arc::new(OutputBoard::default());
    let loop_done = Arc::new(AtomicBool::new(false));
    let mut w = Worker::new(
        start,
        link,
        frames.clone(),
        board.clone(),
        loop_done.clone(),
    );
    w.report_health();
    let name = format!("launchsim-out{}", w.index);
    let (tx, index) = (w.commands.clone(), w.index);
    let handle = std::thread::Builder::new()
        .name(name)
        .spawn(move || {
            match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| w.run())) {
                Ok(r) => r,
                Err(e) => {
                    // The platform must not go on without its output: a
                    // fault (e-stop), then the panic to `finish`.
                    let _ = tx.send(rt_core::command::output_stall_report(index));
                    std::panic::resume_unwind(e)
                }
            }
        })
        .map_err(|e| OutputError {
            key: "output".into(),
            message: format!("cannot start its thread: {e}"),
        })?;
    Ok((OutputThread { handle, loop_done }, frames, board))
}

enum Coder {
    Moog(Box<MoogFsm>),
    Position,
    Direct,
    Template(super::template::Template),
}

struct Worker {
    spec: OutputSpec,
    index: u8,
    link: Link,
    frames: Arc<Handoff<MotionFrame>>,
    board: Arc<OutputBoard>,
    loop_done: Arc<AtomicBool>,
    commands: CommandSender,
    sampler: Sampler,
    coder: Coder,
    stroke: (f64, f64),
    ranges: [(f64, f64); 6],
    reported: Option<(OutputHealth, OutputCause)>,
    /// A fault of this thread's own finding (a failed send for outputs
    /// without answers; lost frames, a sample not finite for all): the
    /// cause and the last time it happened.
    own_fault: Option<(OutputCause, f64)>,
    last: Option<Sample>,
    epoch: Instant,
    report: OutputReport,
    buf: Vec<u8>,
}

impl Worker {
    fn new(
        s: OutputStart,
        link: Link,
        frames: Arc<Handoff<MotionFrame>>,
        board: Arc<OutputBoard>,
        loop_done: Arc<AtomicBool>,
    ) -> Self {
        let coder = match &s.spec.protocol {
            Protocol::Moog(o) => Coder::Moog(Box::new(MoogFsm::new(o.clone(), s.spec.invert))),
            Protocol::M4sPosition => Coder::Position,
            Protocol::M4sDirect => Coder::Direct,
            Protocol::Template(t) => Coder::Template(t.clone()),
        };
        let name = format!(
            "{} ({}, {} → {})",
            u32::from(s.index) + 1,
            s.spec.name,
            s.spec.kind(),
            s.spec.transport
        );
        Self {
            sampler: Sampler::new(s.spec.rate_hz, s.dt_s, s.geometry),
            index: s.index,
            link,
            frames,
            board,
            loop_done,
            commands: s.commands,
            coder,
            stroke: s.stroke_m,
            ranges: s.ranges,
            reported: None,
            own_fault: None,
            last: None,
            epoch: Instant::now(),
            report: OutputReport {
                name,
                ..OutputReport::default()
            },
            buf: Vec::with_capacity(256),
            spec: s.spec,
        }
    }

    fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    fn health(&self) -> (OutputHealth, OutputCause) {
        match (&self.coder, self.own_fault) {
            (Coder::Moog(m), _) => m.health(),
            (_, Some((cause, _))) => (OutputHealth::Fault, cause),
            (_, None) => (OutputHealth::Ready, OutputCause::Healthy),
        }
    }

    /// A fault this thread found: the Moog parks its controller; the
    /// others report it until a second without one, parked.
    fn problem(&mut self, cause: OutputCause, now: f64) {
        match &mut self.coder {
            Coder::Moog(m) => m.fault_from_outside(cause),
            _ => {
                let first = self.own_fault.map_or(cause, |(c, _)| c);
                self.own_fault = Some((first, now));
            }
        }
    }

    /// Sends the health to the executive when it changed (retried while
    /// the queue is full) and refreshes the board.
    fn report_health(&mut self) {
        let h = self.health();
        if self.reported != Some(h) {
            let c = Command {
                kind: CommandKind::Output(OutputChange {
                    output: self.index,
                    health: h.0,
                    cause: h.1,
                }),
                when: When::Now,
                id: command_id(self.index),
            };
            if self.commands.send(c).is_ok() {
                self.reported = Some(h);
                self.report.changes.push(h);
                if h.0 == OutputHealth::Fault {
                    self.report.faults += 1;
                }
            } else {
                self.report.reports_retried += 1;
            }
        }
        let (answers, malformed, state) = match &self.coder {
            Coder::Moog(m) => (
                m.answers.valid,
                m.answers.malformed,
                format!(
                    "{}; sequence {:?}{}",
                    m.controller()
                        .map_or(String::new(), |s| format!("; controller {s:?}")),
                    m.phase(),
                    m.last_error
                        .as_ref()
                        .map_or(String::new(), |e| format!("; last malformed answer: {e}"))
                ),
            ),
            _ => (0, 0, String::new()),
        };
        self.board.set(OutputStatus {
            number: u32::from(self.index) + 1,
            what: format!(
                "{}, {} → {}",
                self.spec.name,
                self.spec.kind(),
                self.spec.transport
            ),
            health: h.0.name().into(),
            message: format!("{}{state}", h.1.text()),
            sent: self.report.sent,
            send_failures: self.report.send_failures,
            answers,
            malformed,
            faults: self.report.faults,
        });
    }

    fn encode(&mut self, sample: Option<&Sample>, now: f64) {
        self.buf.clear();
        let s = sample.or(self.last.as_ref());
        match &mut self.coder {
            Coder::Moog(m) => {
                let (w, d) = m.packet(sample, now);
                self.buf.extend_from_slice(&moog::command(w, &d));
            }
            Coder::Position => {
                let Some(s) = s else { return };
                let p = flip(&s.pose, &self.spec.invert);
                let v = PositionValues {
                    sway_mm: (p[1] * 1e3) as f32,
                    surge_mm: (p[0] * 1e3) as f32,
                    heave_mm: (p[2] * 1e3) as f32,
                    yaw_deg: p[5].to_degrees() as f32,
                    roll_deg: p[3].to_degrees() as f32,
                    pitch_deg: p[4].to_degrees() as f32,
                };
                self.buf.extend_from_slice(&motion4sim::position(&v));
            }
            Coder::Direct => {
                let Some(s) = s else { return };
                let (lo, hi) = self.stroke;
                let mut codes = [motion4sim::DIRECT_MID; 8];
                for (c, l) in codes.iter_mut().zip(s.lengths) {
                    *c = motion4sim::actuator_code(l, lo, hi);
                }
                self.buf.extend_from_slice(&motion4sim::direct(&codes));
            }
            Coder::Template(t) => {
                let Some(s) = s else { return };
                let p = flip(&s.pose, &self.spec.invert);
                let (lo, hi) = self.stroke;
                let values = Values {
                    dofs: std::array::from_fn(|i| {
                        let (a, b) = self.ranges[i];
                        (p[i] - a) / (b - a)
                    }),
                    actuators: std::array::from_fn(|i| (s.lengths[i] - lo) / (hi - lo)),
                };
                let mut out = std::mem::take(&mut self.buf);
                t.render(&values, &mut out);
                self.buf = out;
            }
        }
    }

    fn send(&mut self, sample: Option<&Sample>, now: f64) {
        let sample = match sample {
            Some(s) if !finite(s) => {
                // Never on the wire: the last good sample stands.
                self.report.not_finite += 1;
                self.problem(OutputCause::NotFinite, now);
                self.last.as_ref().copied()
            }
            Some(s) => {
                self.last = Some(*s);
                Some(*s)
            }
            None => None,
        };
        self.encode(sample.as_ref(), now);
        if self.buf.is_empty() {
            return;
        }
        match self.link.send(&self.buf) {
            Ok(()) => self.report.sent += 1,
            Err(_) => {
                self.report.send_failures += 1;
                if !matches!(self.coder, Coder::Moog(_)) {
                    self.problem(OutputCause::SendFailed, now);
                }
            }
        }
        // Healthy again after a second without a problem, parked.
        if let Some((_, last)) = self.own_fault {
            let parked = self
                .last
                .is_none_or(|s| s.state == PlatformState::Parked as u32);
            if parked && now - last >= 1.0 {
                self.own_fault = None;
            }
        }
    }

    fn answers(&mut self, now: f64) {
        let Coder::Moog(m) = &mut self.coder else {
            return;
        };
        let mut buf = [0u8; 2048];
        self.link.receive(&mut buf, |b| m.on_answer(b, now));
    }

    fn run(mut self) -> OutputReport {
        let period = 1.0 / self.spec.rate_hz;
        // A sample leaves within a millisecond of its frame (a twentieth of
        // a 60 Hz period).
        let poll = Duration::from_secs_f64((period / 16.0).clamp(0.0005, 0.001));
        let mut pending: Vec<Sample> = Vec::with_capacity(64);
        let mut next = Instant::now();
        let mut board_at = 0.0;
        // After the loop: the own clock, and when to give up on the park.
        let mut after: Option<(f64, f64, f64)> = None;
        // Before the loop's first frame: the own clock too (a Moog is
        // connected and answers idle before the loop starts, so that a
        // scripted engage can wait for it: `--wait-outputs`); outputs
        // without answers send nothing until there is a sample.
        let mut before_loop = Some(0.0f64);
        loop {
            next += poll;
            let now_i = Instant::now();
            if next > now_i {
                std::thread::park_timeout(next - now_i);
            } else {
                next = now_i;
            }
            let now = self.now();
            self.board.beat(rt_core::pacing::monotonic_ns());
            if self.board.take_stalled() {
                // The control thread reported a fault for us: say how we
                // really are.
                self.reported = None;
            }
            self.answers(now);
            let done = self.loop_done.load(Ordering::Acquire);
            let mut lost = 0;
            while let Some(f) = self.frames.pop() {
                before_loop = None;
                lost += self.sampler.push(&f, |s| pending.push(s));
            }
            if let Some(next_send) = before_loop.filter(|_| !done)
                && now >= next_send
            {
                self.send(None, now);
                before_loop = Some(next_send + period);
            }
            if lost > 0 {
                self.report.frames_lost += lost;
                self.problem(OutputCause::FramesLost, now);
            }
            self.report.samples += pending.len() as u64;
            self.report.max_batch = self.report.max_batch.max(pending.len() as u64);
            for s in std::mem::take(&mut pending) {
                self.send(Some(&s), now);
            }
            if done {
                let (next_send, deadline, deadline_start) = *after.get_or_insert_with(|| {
                    let limit = match &self.spec.protocol {
                        Protocol::Moog(o) => o.park_timeout.as_secs_f64(),
                        _ => 0.0,
                    };
                    (now, now + limit, now)
                });
                // Half a second of PARK at least, unless the controller is
                // known to be down (a hiccup at the end must not abandon a
                // controller that may still be up).
                let settled = match &self.coder {
                    Coder::Moog(m) => {
                        m.settled()
                            && (matches!(m.phase(), Phase::Idle | Phase::Connecting)
                                || now >= deadline_start + 0.5)
                    }
                    _ => true,
                };
                if settled || now > deadline {
                    self.board.finished();
                    self.report.settled = settled;
                    if let Coder::Moog(m) = &self.coder {
                        self.report.answers = (m.answers.valid, m.answers.malformed);
                        self.report.never_answered = m.answers == Default::default();
                    }
                    self.report_health();
                    return self.report;
                }
                if now >= next_send {
                    self.send(None, now);
                    self.report.sent_after_loop += 1;
                    after = Some((next_send + period, deadline, deadline_start));
                }
            }
            if self.reported != Some(self.health()) || now - board_at > 1.0 {
                board_at = now;
                self.report_health();
            }
        }
    }
}

fn finite(s: &Sample) -> bool {
    s.pose.iter().chain(&s.lengths).all(|v| v.is_finite())
}

fn flip(p: &[f64; 6], invert: &[bool; 6]) -> [f64; 6] {
    std::array::from_fn(|i| if invert[i] { -p[i] } else { p[i] })
}
