//! The cueing stage and the platform's state machine.
//!
//! # States and what each promises
//!
//! Every state's setpoint comes out of the safety gate, so every state keeps
//! every DOF and actuator limit ([`super::gate`]). What differs is what the
//! setpoint may do, what ends the state and how long it can last. The time
//! bounds are computed at load from the profile ([`PlatformBounds`], module
//! `validate`) and the loader refuses a profile whose bounds exceed
//! `safety.park_time_s`.
//!
//! | state | the setpoint | ends | bound |
//! | --- | --- | --- | --- |
//! | **parked** | exactly the park pose, velocity and acceleration exactly zero; the motion input is ignored | engage (refused while the motion input is invalid) | — |
//! | **engaging** | a planned straight move from park up to neutral (a gentle S-curve, at least `ramp_s`), each of its states accepted by the gate; the cues are not used | at neutral at rest → active; park → parking; e-stop → e-stop | engage bound |
//! | **active** | follows the cueing (washout, tilt), faded in over 1 s | park or watchdog → parking; e-stop → e-stop | — |
//! | **parking** | 1. *soft stop*: every axis slows to rest along a gentle stop law (half the acceleration, a quarter of the jerk limit), through the gate's checks; at its deadline, or once stopped, 2. *brake* to rest; 3. *descent*: the planned straight move from there down to park (gentle, at least `ramp_s`). The cues cannot feed motion back: they are not used | parked; e-stop → e-stop (from the descent: the descent goes on) | park bound |
//! | **e-stop** | 1. *brake*: every axis stops at once, at the gate's full limits, along the brake the gate certified for the state it was in; 2. *descent*: the planned straight move down to park (fast: full velocity, half the acceleration, a quarter of the jerk limit). An e-stop during a park's descent keeps that descent. No axis is driven away from its park value except by the brake's own stopping motion; heave never rises but by that (the park pose is the platform's lowest: the gate's heave limit is raised to it), and from park nothing moves at all. The cues are not used | parked (engage is refused until then) | e-stop bound |
//!
//! Why the bounds hold from any state: the gate accepts a state only if its
//! brake stops within the measured bound, its strokes stay inside the usable
//! stroke on the way, and the straight line from where it stops down to park
//! keeps every stroke inside (the descent certificate). The brake from an
//! accepted state is therefore always available and always leads to a state
//! from which the certified descent leads to park; the descent's duration
//! is bounded by the longest move of the workspace (it grows with every
//! distance). The soft stop has a deadline (its measured bound) after which
//! the park brakes. A planned state of the engage that the gate would not
//! accept (never seen) makes the gate brake instead and the platform park.
//!
//! Commands at one tick apply in the executive's order: e-stop, reset,
//! abort, engage, park, fire. Park while parked, parking or in e-stop, and
//! e-stop while parked, change nothing. Engage while engaging or active
//! changes nothing; while parking or in e-stop it is refused with the
//! reason. The watchdog (invalid motion input or dropped ticks for
//! `watchdog_s`) parks an engaging or active platform. Each completed park
//! and e-stop is reported with its measured time ([`Cueing::take_parked`]).

use super::config::{
    CueingStats, PlatformCommand, PlatformConfig, PlatformError, PlatformRefusal, PlatformState,
    err,
};
use super::filter::{Cue, Lti};
use super::gate::AxisLimits;
use super::gate::{Drive, Gate, GateReport, Target};
use super::geometry::{self, Pose};
use super::interlock::{Interlock, OutputChange};
use super::motion::vehicle_motion;
use super::plan::{self, LinePlan};
use super::validate::PlatformBounds;
use crate::frame::{BodyKinematics, PlatformSetpoint, STANDARD_GRAVITY_M_PER_S2, flags};

/// The tilt channel reaches its full rate in this time, s (assumed: smooth
/// onset of the tilt, well below the 1-2 s the washout corners imply).
const TILT_RAMP_S: f64 = 0.2;
/// Gain of the tilt limiter's linear region, 1/s (a 0.25 s lag, well
/// inside the low-pass's own 0.8 s).
const TILT_GAIN: f64 = 4.0;

/// After engaging, the cues fade in over this time, s (assumed: long
/// against a tick, short against the washout's return of ~5 s).
pub const BLEND_S: f64 = 1.0;

/// What brought the platform down to park.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopCause {
    /// A park command.
    Park,
    /// An e-stop.
    EStop,
    /// The watchdog (invalid motion input or dropped ticks).
    Watchdog,
    /// The gate refused a planned state of the engage.
    PlanRefused,
}

impl StopCause {
    /// Its name in events.
    pub fn name(self) -> &'static str {
        match self {
            Self::Park => "park",
            Self::EStop => "e-stop",
            Self::Watchdog => "watchdog park",
            Self::PlanRefused => "park after a refused engage step",
        }
    }
}

/// A park or e-stop that reached parked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParkReport {
    /// What started it.
    pub cause: StopCause,
    /// Ticks from its command's tick to the tick that parked, inclusive.
    pub ticks: u64,
    /// The profile's bound for it, ticks.
    pub bound_ticks: u64,
}

#[derive(Clone, Copy, Debug)]
enum Mode {
    Parked,
    Engaging(LinePlan),
    Active,
    /// A park's soft stop; the brake from tick `deadline` on.
    SoftStop {
        deadline: u64,
    },
    Braking,
    Descending(LinePlan),
}

/// The cueing stage with its safety gate and state machine.
#[derive(Clone, Debug)]
pub struct Cueing {
    cfg: PlatformConfig,
    bounds: PlatformBounds,
    /// The gate's limits (`PlatformConfig::gate_limits`).
    limits: [AxisLimits; 6],
    dt: f64,
    dt_ns: u64,
    mode: Mode,
    /// An e-stop is in force (engage refused) until parked.
    estop: bool,
    /// What is bringing the platform down, and since which tick.
    stopping: Option<(StopCause, u64)>,
    parked: Option<ParkReport>,
    trans: [Lti; 3],
    rot: [Lti; 3],
    tilt_lp: [Lti; 2],
    /// The inputs' low-pass (`cueing.prefilter_hz`), per DOF.
    pre: Option<[Lti; 6]>,
    tilt: [f64; 2],
    tilt_rate: [f64; 2],
    warm: bool,
    prev_target_a: [f64; 6],
    gate: Gate,
    invalid_ticks: u64,
    watchdog_ticks: u64,
    onset_ticks: u64,
    onset_left: u64,
    last_shot: u32,
    stats: CueingStats,
    park_pose: Pose,
    tick: u64,
    active_since: u64,
    /// The outputs' controllers ([`super::interlock`]).
    interlock: Interlock,
}

impl Cueing {
    /// Validates `cfg` for tick `dt_ns` and builds the stage, parked.
    pub fn new(cfg: PlatformConfig, dt_ns: u64) -> Result<Self, PlatformError> {
        let dt = dt_ns as f64 * 1e-9;
        let (bounds, gate) = cfg.check(dt)?;
        let mk = |hp, rot: bool, i: usize| {
            cfg.high_pass(
                hp,
                rot,
                dt,
                &format!("washout.{}", super::config::DOF_NAMES[i]),
            )
        };
        let trans = [
            mk(&cfg.translation_hp[0], false, 0)?,
            mk(&cfg.translation_hp[1], false, 1)?,
            mk(&cfg.translation_hp[2], false, 2)?,
        ];
        let rot = [
            mk(&cfg.rotation_hp[0], true, 3)?,
            mk(&cfg.rotation_hp[1], true, 4)?,
            mk(&cfg.rotation_hp[2], true, 5)?,
        ];
        let lp = Lti::low_pass_2(cfg.tilt.omega, cfg.tilt.zeta, dt)
            .ok_or_else(|| err("tilt.omega_rad_s", "invalid low-pass"))?;
        let pre = match cfg.prefilter_rad_s {
            None => None,
            Some(w) => {
                let f = Lti::low_pass_2(w, std::f64::consts::FRAC_1_SQRT_2, dt)
                    .ok_or_else(|| err("cueing.prefilter_hz", "invalid low-pass"))?;
                Some([f; 6])
            }
        };
        let park = cfg.park_pose();
        Ok(Self {
            bounds,
            limits: cfg.gate_limits(),
            dt,
            dt_ns,
            mode: Mode::Parked,
            estop: false,
            stopping: None,
            parked: None,
            trans,
            rot,
            tilt_lp: [lp, lp],
            pre,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
            warm: false,
            prev_target_a: [0.0; 6],
            gate,
            invalid_ticks: 0,
            watchdog_ticks: ((cfg.watchdog_s / dt).ceil() as u64).max(1),
            onset_ticks: (cfg.onset_s / dt).round() as u64,
            onset_left: 0,
            last_shot: 0,
            stats: CueingStats::default(),
            park_pose: park,
            tick: 0,
            active_since: 0,
            interlock: Interlock::default(),
            cfg,
        })
    }

    /// The tick the stage was built for, ns.
    pub fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    /// The profile.
    pub fn config(&self) -> &PlatformConfig {
        &self.cfg
    }

    /// What park, e-stop and engage promise for this profile and tick.
    pub fn bounds(&self) -> &PlatformBounds {
        &self.bounds
    }

    /// Operating state.
    pub fn state(&self) -> PlatformState {
        match self.mode {
            Mode::Parked => PlatformState::Parked,
            Mode::Engaging(_) => PlatformState::Engaging,
            Mode::Active => PlatformState::Active,
            _ if self.estop => PlatformState::EStop,
            _ => PlatformState::Parking,
        }
    }

    /// Within parking or e-stop: "soft stop", "brake" or "descent" ("" in
    /// the other states).
    pub fn phase(&self) -> &'static str {
        match self.mode {
            Mode::SoftStop { .. } => "soft stop",
            Mode::Braking => "brake",
            Mode::Descending(_) => "descent",
            _ => "",
        }
    }

    /// Counters.
    pub fn stats(&self) -> &CueingStats {
        &self.stats
    }

    /// The gate (tests, reports).
    pub fn gate(&self) -> &Gate {
        &self.gate
    }

    /// The park or e-stop completed in the last tick, once.
    pub fn take_parked(&mut self) -> Option<ParkReport> {
        self.parked.take()
    }

    /// An output's report on its controller, at a tick boundary: a fault
    /// e-stops the platform (module [`super::interlock`]).
    pub fn output(&mut self, change: OutputChange) {
        if self.interlock.apply(change) {
            let _ = self.command(PlatformCommand::EStop);
        }
    }

    /// The outputs' controllers as the stage knows them.
    pub fn interlock(&self) -> &Interlock {
        &self.interlock
    }

    fn begin_park(&mut self, cause: StopCause) {
        self.mode = Mode::SoftStop {
            deadline: self.tick + self.bounds.soft_ticks,
        };
        self.stopping = Some((cause, self.tick));
    }

    /// Applies a command at a tick boundary (state by state: module doc).
    pub fn command(&mut self, c: PlatformCommand) -> Result<(), PlatformRefusal> {
        match c {
            PlatformCommand::Engage => match self.mode {
                _ if self.estop => Err(PlatformRefusal::EStopActive),
                Mode::SoftStop { .. } | Mode::Braking | Mode::Descending(_) => {
                    Err(PlatformRefusal::Parking)
                }
                _ if self.invalid_ticks > 0 => Err(PlatformRefusal::InputFault),
                Mode::Engaging(_) | Mode::Active => Ok(()),
                Mode::Parked => {
                    if let Some((output, fault, cause)) = self.interlock.holding() {
                        return Err(PlatformRefusal::Output {
                            output,
                            fault,
                            cause,
                        });
                    }
                    self.mode =
                        Mode::Engaging(LinePlan::new(self.park_pose, [0.0; 6], self.bounds.engage));
                    Ok(())
                }
            },
            PlatformCommand::Park => {
                if matches!(self.mode, Mode::Engaging(_) | Mode::Active) {
                    self.begin_park(StopCause::Park);
                }
                Ok(())
            }
            PlatformCommand::EStop => {
                match self.mode {
                    Mode::Parked => {}
                    Mode::Engaging(_) | Mode::Active | Mode::SoftStop { .. } => {
                        self.mode = Mode::Braking;
                        self.estop = true;
                        self.stopping = Some((StopCause::EStop, self.tick));
                    }
                    Mode::Braking | Mode::Descending(_) => {
                        // Already on the way down: the e-stop keeps it and
                        // is timed from now.
                        self.estop = true;
                        self.stopping = Some((StopCause::EStop, self.tick));
                    }
                }
                Ok(())
            }
        }
    }

    /// Ticks that were not executed (the loop dropped them): they count
    /// towards the watchdog like ticks without valid motion.
    pub fn note_gap(&mut self, ticks: u64) {
        self.invalid_ticks = self.invalid_ticks.saturating_add(ticks);
        self.check_watchdog();
    }

    fn check_watchdog(&mut self) {
        if self.invalid_ticks >= self.watchdog_ticks
            && matches!(self.mode, Mode::Engaging(_) | Mode::Active)
        {
            self.begin_park(StopCause::Watchdog);
            self.stats.watchdog_parks += 1;
        }
    }

    /// The brake has stopped the platform: zero its residue and plan the
    /// way down (fast for an e-stop, gentle for a park). A way that cannot
    /// be planned or certified (never seen) keeps it at rest, counted.
    fn start_descent(&mut self) {
        if !self.gate.settle() {
            return;
        }
        let pose = self.gate.pose();
        let d: Pose = std::array::from_fn(|i| self.park_pose[i] - pose[i]);
        let (share, min_ticks) = if self.estop {
            (self.bounds.fast, 0)
        } else {
            (self.bounds.gentle, self.bounds.ramp_ticks)
        };
        let planned = plan::line_profile(&d, &self.limits, share, self.dt, min_ticks);
        match planned {
            Some(p) if self.gate.certify_descent(&pose, 0.0).is_some() => {
                self.mode = Mode::Descending(LinePlan::new(pose, self.park_pose, p));
            }
            _ => self.stats.unproven += 1,
        }
    }

    fn arrive_parked(&mut self) {
        self.gate.rest_at(&self.park_pose);
        self.mode = Mode::Parked;
        if let Some((cause, since)) = self.stopping.take() {
            let ticks = self.tick + 1 - since;
            let bound_ticks = if cause == StopCause::EStop {
                self.bounds.estop_ticks
            } else {
                self.bounds.park_ticks
            };
            self.stats.parks += 1;
            self.stats.longest_park_ticks = self.stats.longest_park_ticks.max(ticks);
            self.parked = Some(ParkReport {
                cause,
                ticks,
                bound_ticks,
            });
        }
        self.estop = false;
    }

    /// One tick: vehicle motion in, setpoint out (with its frame flags).
    /// `valid` is false when the motion source failed this tick. No
    /// allocation, no lock, no panic.
    pub fn tick(
        &mut self,
        truck: &BodyKinematics,
        launcher: &BodyKinematics,
        shot_index: u32,
        valid: bool,
    ) -> (PlatformSetpoint, u32) {
        let m = vehicle_motion(&self.cfg, truck, launcher);
        let (f, al) = (m.specific_force, m.angular_acceleration);
        let valid = valid && f.iter().chain(&al).all(|v| v.is_finite());
        let mut out_flags = 0;
        let (cue, cue_rot, tilt_cue) = if valid {
            self.invalid_ticks = 0;
            self.cue(&f, &al, shot_index)
        } else {
            self.invalid_ticks = self.invalid_ticks.saturating_add(1);
            self.stats.input_faults += 1;
            self.warm = false; // re-settle on the next valid input
            self.tilt = [0.0; 2];
            self.tilt_rate = [0.0; 2];
            out_flags |= flags::PLATFORM_FAULT;
            self.check_watchdog();
            (
                [Cue::default(); 6],
                [Cue::default(); 2],
                [Cue::default(); 2],
            )
        };
        let active_cues = matches!(self.mode, Mode::Active) && valid;
        let report = match self.mode {
            Mode::Parked => GateReport::default(),
            Mode::Engaging(mut p) => {
                let next = p.peek();
                let r = self.gate.step(Drive::Plan(&next));
                if r.plan_refused {
                    self.stats.plan_refusals += 1;
                    self.mode = Mode::Braking;
                    self.stopping = Some((StopCause::PlanRefused, self.tick));
                } else {
                    p.advance();
                    self.mode = if p.done() {
                        // Active from the next tick; the tilt starts from the
                        // level platform and comes in at the perception rate.
                        self.active_since = self.tick + 1;
                        self.tilt = [0.0; 2];
                        self.tilt_rate = [0.0; 2];
                        Mode::Active
                    } else {
                        Mode::Engaging(p)
                    };
                }
                r
            }
            Mode::Active => {
                let targets = if valid {
                    self.active_targets(&cue, &tilt_cue)
                } else {
                    [Target::default(); 6]
                };
                let r = self.gate.step(Drive::Track(&targets));
                if valid {
                    self.tilt_anti_windup(&r, &cue_rot);
                }
                r
            }
            Mode::SoftStop { deadline } => {
                let r = self.gate.step(Drive::SoftStop);
                if self.gate.stopped() || self.tick >= deadline {
                    self.mode = Mode::Braking;
                }
                r
            }
            Mode::Braking => {
                let r = self.gate.step(Drive::Brake);
                if self.gate.at_rest() {
                    self.start_descent();
                }
                r
            }
            Mode::Descending(mut p) => {
                let next = p.advance();
                let r = self.gate.step(Drive::Descend(&next));
                if p.done() {
                    self.arrive_parked();
                } else {
                    self.mode = Mode::Descending(p);
                }
                r
            }
        };
        if !active_cues {
            self.prev_target_a = [0.0; 6];
        }
        if report.limited_dofs != 0 || report.actuator_limited {
            self.stats.limited_ticks += 1;
            out_flags |= flags::LIMIT_ACTIVE;
        }
        if report.unproven {
            self.stats.unproven += 1;
            out_flags |= flags::PLATFORM_FAULT;
        }
        if matches!(self.mode, Mode::Parked) {
            out_flags |= flags::PARKED;
        }
        if matches!(self.mode, Mode::Descending(_)) {
            out_flags |= flags::DESCENDING;
        }
        if self.interlock.faulted() {
            out_flags |= flags::PLATFORM_FAULT;
        }
        self.tick += 1;
        (self.setpoint(report), out_flags)
    }

    /// The washout and tilt channels for valid input: the six cues, the
    /// rotational cues of roll and pitch, and the tilt.
    fn cue(
        &mut self,
        f: &[f64; 3],
        al: &[f64; 3],
        shot_index: u32,
    ) -> ([Cue; 6], [Cue; 2], [Cue; 2]) {
        let g = STANDARD_GRAVITY_M_PER_S2;
        let mut cue = [Cue::default(); 6];
        // The tilt part of roll and pitch, kept apart: it is rate-limited
        // already and is not faded in.
        let mut tilt_cue = [Cue::default(); 2];
        let ul = self.cfg.input_limit_m_s2;
        let ur = self.cfg.input_limit_rad_s2;
        let u_t = [f[0], f[1], f[2] - g];
        if shot_index != self.last_shot {
            self.last_shot = shot_index;
            self.onset_left = self.onset_ticks;
        }
        let tl = self.cfg.tilt;
        let tilt_in = [
            (tl.scale * f[1]).clamp(-ul, ul),
            (tl.scale * f[0]).clamp(-ul, ul),
        ];
        // Scaled and clipped, then (if the profile asks) low-passed.
        let mut w = [0.0; 6];
        for i in 0..3 {
            w[i] = (self.cfg.scale_translation[i] * u_t[i]).clamp(-ul, ul);
            w[i + 3] = (self.cfg.scale_rotation[i] * al[i]).clamp(-ur, ur);
        }
        if !self.warm {
            if let Some(pre) = self.pre.as_mut() {
                for (f, u) in pre.iter_mut().zip(w) {
                    f.settle(u);
                }
            }
            for i in 0..3 {
                self.trans[i].settle(w[i]);
                self.rot[i].settle(w[i + 3]);
            }
            for (lp, u) in self.tilt_lp.iter_mut().zip(tilt_in) {
                lp.settle(u);
            }
            self.warm = true;
        }
        if let Some(pre) = self.pre.as_mut() {
            for (f, u) in pre.iter_mut().zip(w.iter_mut()) {
                *u = f.step(*u).p * f.low_pass_gain();
            }
        }
        for i in 0..3 {
            cue[i] = self.trans[i].step(w[i]);
            cue[i + 3] = self.rot[i].step(w[i + 3]);
        }
        // Tilt: roll = asin(f_y/g), pitch = −asin(f_x/g) (REP-103: a nose-up
        // pitch is negative about +y and puts gravity along +x).
        let rate = if self.onset_left > 0 {
            0.0
        } else {
            tl.rate_limit_rad_s * self.dt
        };
        let smax = tl.max_rad.sin();
        let cue_rot = [cue[3], cue[4]];
        for k in 0..2 {
            let flp = self.tilt_lp[k].step(tilt_in[k]).p * self.tilt_lp[k].low_pass_gain();
            let s = (flp / g).clamp(-smax, smax);
            let want = if k == 0 { s.asin() } else { -s.asin() };
            // Second-order rate limiter: the tilt rate stays below 97 % of
            // the perception threshold (margin for the gate's tracking)
            // and changes smoothly (full rate in TILT_RAMP_S), braking
            // so as to arrive at the wanted angle without overshoot.
            let rmax = 0.97 * rate / self.dt;
            let amax = 0.97 * tl.rate_limit_rad_s / TILT_RAMP_S;
            let e = want - self.tilt[k];
            // Linear near the wanted angle (no bang-bang chatter), the
            // square-root braking law far from it.
            let r_des = (e.signum() * (2.0 * amax * e.abs()).sqrt().min(TILT_GAIN * e.abs()))
                .clamp(-rmax, rmax);
            let dr = (r_des - self.tilt_rate[k]).clamp(-amax * self.dt, amax * self.dt);
            let r = self.tilt_rate[k] + dr;
            self.tilt[k] += r * self.dt;
            let acc = dr / self.dt;
            self.tilt_rate[k] = r;
            tilt_cue[k] = Cue {
                p: self.tilt[k],
                v: r,
                a: acc,
            };
        }
        self.onset_left = self.onset_left.saturating_sub(1);
        let filters_ok = self
            .trans
            .iter()
            .chain(&self.rot)
            .chain(&self.tilt_lp)
            .chain(self.pre.iter().flatten())
            .all(Lti::is_finite)
            && self
                .tilt
                .iter()
                .chain(&self.tilt_rate)
                .all(|v| v.is_finite());
        if !filters_ok {
            self.warm = false;
            self.tilt = [0.0; 2];
            self.tilt_rate = [0.0; 2];
        }
        (cue, cue_rot, tilt_cue)
    }

    /// The targets of the active state: the cues faded in over
    /// [`BLEND_S`] after engaging (raised cosine w(t), product rule for the
    /// derivatives), so what the washout outputs at that moment reaches the
    /// platform smoothly instead of as a step, plus the tilt.
    fn active_targets(&mut self, cue: &[Cue; 6], tilt_cue: &[Cue; 2]) -> [Target; 6] {
        let n = (BLEND_S / self.dt).max(1.0);
        let k = self.tick.saturating_sub(self.active_since) as f64;
        let (w, dw, ddw) = if k >= n {
            (1.0, 0.0, 0.0)
        } else {
            let big_t = n * self.dt;
            let om = std::f64::consts::PI / big_t;
            let (sn, cs) = (std::f64::consts::PI * k / n).sin_cos();
            (0.5 * (1.0 - cs), 0.5 * om * sn, 0.5 * om * om * cs)
        };
        let mut t = [Target::default(); 6];
        for i in 0..6 {
            let c = cue[i];
            let tc = if (3..5).contains(&i) {
                tilt_cue[i - 3]
            } else {
                Cue::default()
            };
            let a = w * c.a + 2.0 * dw * c.v + ddw * c.p + tc.a;
            t[i] = Target {
                p: w * c.p + tc.p,
                v: w * c.v + dw * c.p + tc.v,
                a,
                j: (a - self.prev_target_a[i]) / self.dt,
            };
            self.prev_target_a[i] = a;
        }
        t
    }

    /// Tilt anti-windup: when the braking check (not a mere jerk cut) held
    /// roll or pitch, the tilt channel continues from where the platform
    /// is, at the platform's rate (within the tilt limits), so it resumes at
    /// the perception rate instead of the gate catching up at full speed.
    fn tilt_anti_windup(&mut self, report: &GateReport, cue_rot: &[Cue; 2]) {
        let rmax = 0.97 * self.cfg.tilt.rate_limit_rad_s;
        let tmax = self.cfg.tilt.max_rad;
        for k in 0..2 {
            if report.actuator_limited || report.braked_dofs & (1 << (3 + k)) != 0 {
                let g = self.gate.state()[3 + k];
                self.tilt[k] = (g.p - cue_rot[k].p).clamp(-tmax, tmax);
                self.tilt_rate[k] = (g.v - cue_rot[k].v).clamp(-rmax, rmax);
            }
        }
    }

    fn setpoint(&self, report: GateReport) -> PlatformSetpoint {
        let s = self.gate.state();
        let h = self.cfg.geometry.neutral_height_m;
        PlatformSetpoint {
            position_m: [s[0].p, s[1].p, s[2].p + h],
            orientation_xyzw: geometry::quaternion(s[3].p, s[4].p, s[5].p),
            rpy_rad: [s[3].p, s[4].p, s[5].p],
            velocity_m_per_s: [s[0].v, s[1].v, s[2].v],
            rpy_rate_rad_per_s: [s[3].v, s[4].v, s[5].v],
            acceleration_m_per_s2: [s[0].a, s[1].a, s[2].a],
            rpy_acceleration_rad_per_s2: [s[3].a, s[4].a, s[5].a],
            actuator_length_m: self.gate.lengths(),
            state: self.state() as u32,
            limits: report.limited_dofs | if report.actuator_limited { 1 << 6 } else { 0 },
        }
    }
}
