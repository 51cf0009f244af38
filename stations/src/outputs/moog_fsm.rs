//! The Moog output's state machine: launchsim's platform state and the
//! controller's answers in, the next packet and the controller's health
//! out. No sockets and no clock (times are passed in, s): unit-tested here,
//! driven by the output thread.
//!
//! The sequence, after the MCIS project's send thread (`MCIS_MB_interface.cpp`,
//! E. Loewenthal 2018, BSD-3; NOTES.md, issue 18), mapped onto launchsim's
//! platform states:
//!
//! | phase | sends | leaves when |
//! |---|---|---|
//! | connecting | `DOF_MODE`, neutral | the first valid answer: idle → *idle*; engaged (left engaged) → *parking*; a fault → *fault* |
//! | idle | `NEW_POSITION`, neutral | the platform engages → *engaging* |
//! | engaging | `START`, neutral | the controller reports engaged → *engaged*; not within `engage_timeout` → fault; the platform parks or e-stops → *parking* |
//! | engaged | `NEW_POSITION`: neutral while launchsim's own engage ramp runs, then the samples | the platform's way down begins (`DESCENDING`), an e-stop, parked → *parking*; the controller leaves engaged → fault |
//! | parking | `PARK` | the controller reports idle → *idle*; not within `park_timeout` → fault |
//! | fault | `PARK` | the controller idle with no latched faults, answering, and the platform parked → *idle* (health ready) |
//!
//! E-stop is the controller's own `PARK` at once: the fastest stop the
//! protocol offers that ends with the platform down (`DISABLE` is not used:
//! what it does to a moving platform is not in any source here). A park
//! follows the gate's soft stop and brake with `NEW_POSITION` frames, then
//! hands over to the controller's `PARK` where the gate would descend.
//!
//! Faults (each is an `OutputCause`): latched faults or a fault state
//! (8-10); a state the phase does not allow (engaged → anything but
//! engaged; disabled or inhibited); no valid answer within `watchdog`;
//! `garbage_limit` malformed answers in a row (wrong length, non-finite
//! feedback, an undefined state nibble); the engage or park timeouts; the
//! platform moving away from neutral while the controller is not yet
//! engaged (launchsim's engage ramp ended before the controller's).

use rt_core::cueing::{OutputCause, OutputHealth, PlatformState, Pose};
use rt_core::frame::flags;

use super::moog::{Dofs, MachineState, Response, mcw};
use super::sample::Sample;
use super::spec::MoogOptions;

/// Where the sequence is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// No answer yet.
    Connecting,
    /// The controller idle, launchsim's platform parked.
    Idle,
    /// `START` sent since `since`.
    Engaging {
        /// s.
        since: f64,
    },
    /// The controller engaged.
    Engaged,
    /// `PARK` sent since `since`.
    Parking {
        /// s.
        since: f64,
    },
    /// Faulted, for `cause`.
    Fault(OutputCause),
}

/// Counters of the answers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AnswerCounts {
    /// Valid answers.
    pub valid: u64,
    /// Malformed answers.
    pub malformed: u64,
}

/// See the module documentation.
#[derive(Clone, Debug)]
pub struct MoogFsm {
    opts: MoogOptions,
    invert: [bool; 6],
    phase: Phase,
    last_ok: Option<f64>,
    garbage_run: u32,
    controller: Option<MachineState>,
    latched: u32,
    /// Engaged, and launchsim's platform has been active since: its
    /// samples go to the controller (before, its own engage ramp runs below
    /// neutral, where the controller already is).
    following: bool,
    /// Valid answers without a malformed one or a silence since this time.
    healthy_since: Option<f64>,
    /// Answers seen.
    pub answers: AnswerCounts,
    /// The last malformed answer's error.
    pub last_error: Option<String>,
}

/// A faulted controller is healthy again after this long of valid
/// answers, s (a garbling one must not flap between fault and ready).
pub const HEALTHY_S: f64 = 1.0;

/// How far from neutral still counts as neutral (m, rad).
const NEUTRAL_EPS: f64 = 1e-6;

impl MoogFsm {
    /// A sequence, connecting.
    pub fn new(opts: MoogOptions, invert: [bool; 6]) -> Self {
        Self {
            opts,
            invert,
            phase: Phase::Connecting,
            last_ok: None,
            garbage_run: 0,
            controller: None,
            latched: 0,
            following: false,
            healthy_since: None,
            answers: AnswerCounts::default(),
            last_error: None,
        }
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The controller's last reported state.
    pub fn controller(&self) -> Option<MachineState> {
        self.controller
    }

    /// The health to report: waiting while connecting, fault with its
    /// cause, ready otherwise.
    pub fn health(&self) -> (OutputHealth, OutputCause) {
        match self.phase {
            Phase::Connecting => (OutputHealth::Waiting, OutputCause::Connecting),
            Phase::Fault(c) => (OutputHealth::Fault, c),
            // Not ready for an engage until it is down again.
            Phase::Parking { .. } => (OutputHealth::Waiting, OutputCause::ControllerBusy),
            _ => (OutputHealth::Ready, OutputCause::Healthy),
        }
    }

    /// Nothing left to wait for at the end: the controller is idle (or
    /// never answered), or faulted and down, or it stopped answering
    /// sensibly (silent, garbage: `PARK` has gone out since the fault, and
    /// no answer will confirm it).
    pub fn settled(&self) -> bool {
        match self.phase {
            Phase::Idle | Phase::Connecting => true,
            Phase::Fault(OutputCause::Silent | OutputCause::Garbage) => true,
            Phase::Fault(_) => matches!(
                self.controller,
                Some(MachineState::Idle | MachineState::Fault(_) | MachineState::Disabled)
            ),
            _ => false,
        }
    }

    /// A fault the output thread found (lost frames, a sample not finite):
    /// the controller is parked like for its own.
    pub fn fault_from_outside(&mut self, cause: OutputCause) {
        self.fault(cause);
    }

    fn fault(&mut self, cause: OutputCause) {
        self.following = false;
        self.healthy_since = None;
        if !matches!(self.phase, Phase::Fault(_)) {
            self.phase = Phase::Fault(cause);
        }
    }

    /// One datagram from the controller.
    pub fn on_answer(&mut self, bytes: &[u8], now: f64) {
        let r = match Response::parse(bytes) {
            Ok(r) if !matches!(r.state(), MachineState::Other(_)) => r,
            other => {
                self.answers.malformed += 1;
                self.garbage_run += 1;
                self.healthy_since = None;
                self.last_error = Some(match other {
                    Err(e) => e.to_string(),
                    Ok(r) => format!("undefined machine state {:#x}", r.state_word & 0xf),
                });
                if self.garbage_run >= self.opts.garbage_limit {
                    self.fault(OutputCause::Garbage);
                }
                return;
            }
        };
        self.answers.valid += 1;
        self.garbage_run = 0;
        if self
            .last_ok
            .is_none_or(|t| now - t > self.opts.watchdog.as_secs_f64())
        {
            self.healthy_since = None; // after a silence
        }
        self.healthy_since.get_or_insert(now);
        self.last_ok = Some(now);
        let s = r.state();
        self.controller = Some(s);
        self.latched = r.latched_faults;
        if r.latched_faults != 0 || matches!(s, MachineState::Fault(_)) {
            self.fault(OutputCause::ControllerFault);
            return;
        }
        match (self.phase, s) {
            (Phase::Connecting, MachineState::Idle) => self.phase = Phase::Idle,
            (Phase::Connecting, MachineState::Engaged | MachineState::Standby) => {
                // Left up by an earlier run: bring it down first.
                self.phase = Phase::Parking { since: now }
            }
            (Phase::Connecting, MachineState::PowerUp | MachineState::Parking) => {}
            (Phase::Engaging { .. }, MachineState::Engaged) => self.phase = Phase::Engaged,
            (Phase::Engaged, MachineState::Engaged) => {}
            (Phase::Engaged, _) => self.fault(OutputCause::UnexpectedState),
            (Phase::Parking { .. }, MachineState::Idle) => self.phase = Phase::Idle,
            (_, MachineState::Disabled | MachineState::Inhibited) => {
                self.fault(OutputCause::UnexpectedState)
            }
            _ => {}
        }
    }

    /// The packet for one send instant: `sample` is the newest sample of
    /// the gate's output (`None` once the loop has ended).
    pub fn packet(&mut self, sample: Option<&Sample>, now: f64) -> (u32, Dofs) {
        let parked = sample.is_none_or(|s| s.state == PlatformState::Parked as u32);
        self.check(now, parked);
        let neutral = self.dofs(&[0.0; 6]);
        let state = sample.map_or(PlatformState::Parked as u32, |s| s.state);
        let descending = sample.is_some_and(|s| s.flags & flags::DESCENDING != 0);
        let going_down = descending
            || state == PlatformState::EStop as u32
            || state == PlatformState::Parked as u32;
        let rising =
            state == PlatformState::Engaging as u32 || state == PlatformState::Active as u32;
        let away = sample.is_some_and(|s| s.pose.iter().any(|v| v.abs() > NEUTRAL_EPS));
        match self.phase {
            Phase::Connecting if !parked => {
                // Engage is held back until the first answer: a platform
                // that moves anyway is not followed.
                self.fault(OutputCause::NotEngaged);
                (mcw::PARK, neutral)
            }
            Phase::Connecting => (mcw::DOF_MODE, neutral),
            Phase::Idle => {
                if rising && !going_down {
                    self.phase = Phase::Engaging { since: now };
                    (mcw::START, neutral)
                } else {
                    (mcw::NEW_POSITION, neutral)
                }
            }
            Phase::Engaging { .. } if !rising || going_down => {
                self.phase = Phase::Parking { since: now };
                (mcw::PARK, neutral)
            }
            Phase::Engaging { .. } => {
                if state == PlatformState::Active as u32 && away {
                    self.fault(OutputCause::NotEngaged);
                    return (mcw::PARK, neutral);
                }
                (mcw::START, neutral)
            }
            Phase::Engaged => {
                self.following |= state == PlatformState::Active as u32;
                if going_down || sample.is_none() || (!rising && !self.following) {
                    // Down: the controller's own park (from neutral when
                    // launchsim's platform never got to follow).
                    self.following = false;
                    self.phase = Phase::Parking { since: now };
                    return (mcw::PARK, neutral);
                }
                match sample {
                    Some(s) if self.following => (mcw::NEW_POSITION, self.dofs(&s.pose)),
                    _ => (mcw::NEW_POSITION, neutral),
                }
            }
            Phase::Parking { .. } | Phase::Fault(_) => (mcw::PARK, neutral),
        }
    }

    /// Timeouts, the watchdog, and the way back from a fault.
    fn check(&mut self, now: f64, parked: bool) {
        let silent = match self.last_ok {
            Some(t) => now - t > self.opts.watchdog.as_secs_f64(),
            None => false,
        };
        match self.phase {
            Phase::Connecting => {}
            // Healthy again: answering, idle, no latched faults, and
            // launchsim's platform parked.
            // For a second of valid answers without a malformed one.
            Phase::Fault(_)
                if parked
                    && !silent
                    && self.controller == Some(MachineState::Idle)
                    && self.latched == 0
                    && self.garbage_run == 0
                    && self.healthy_since.is_some_and(|t| now - t >= HEALTHY_S) =>
            {
                self.phase = Phase::Idle;
            }
            Phase::Fault(_) => {}
            _ if silent => self.fault(OutputCause::Silent),
            Phase::Engaging { since } if now - since > self.opts.engage_timeout.as_secs_f64() => {
                self.fault(OutputCause::EngageTimeout)
            }
            Phase::Parking { since } if now - since > self.opts.park_timeout.as_secs_f64() => {
                self.fault(OutputCause::ParkTimeout)
            }
            _ => {}
        }
    }

    /// A pose (launchsim's frame, relative to neutral) as the packet's DOFs:
    /// roll, pitch, heave, surge, yaw, lateral.
    pub fn dofs(&self, pose: &Pose) -> Dofs {
        let mut p = *pose;
        for (v, inv) in p.iter_mut().zip(self.invert) {
            if inv {
                *v = -*v;
            }
        }
        let [x, y, z, roll, pitch, yaw] = p;
        let s = if self.opts.frd { -1.0 } else { 1.0 };
        [
            roll as f32,
            (s * pitch) as f32,
            (s * z + self.opts.heave_offset_m) as f32,
            x as f32,
            (s * yaw) as f32,
            (s * y) as f32,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::super::moog::Response;
    use super::*;
    use std::time::Duration;

    fn opts() -> MoogOptions {
        MoogOptions {
            watchdog: Duration::from_millis(250),
            garbage_limit: 3,
            engage_timeout: Duration::from_secs(5),
            park_timeout: Duration::from_secs(5),
            frd: true,
            heave_offset_m: 0.0,
        }
    }

    fn answer(state: u32, faults: u32) -> [u8; 40] {
        Response {
            latched_faults: faults,
            discrete_io: 0,
            state_word: state,
            feedback: [0.0; 6],
        }
        .to_bytes()
    }

    fn sample(state: PlatformState, pose: Pose, fl: u32) -> Sample {
        Sample {
            k: 0,
            pose,
            lengths: [0.0; 6],
            state: state as u32,
            flags: fl,
        }
    }

    #[test]
    fn engage_launch_and_park_follow_the_documented_sequence() {
        let mut m = MoogFsm::new(opts(), [false; 6]);
        let parked = sample(PlatformState::Parked, [0.0; 6], flags::PARKED);
        assert_eq!(m.packet(Some(&parked), 0.0).0, mcw::DOF_MODE);
        assert_eq!(m.health().0, OutputHealth::Waiting);
        m.on_answer(&answer(1, 0), 0.01);
        assert_eq!(m.health().0, OutputHealth::Ready);
        assert_eq!(m.packet(Some(&parked), 0.02).0, mcw::NEW_POSITION);
        let eng = sample(PlatformState::Engaging, [0.0, 0.0, -0.1, 0.0, 0.0, 0.0], 0);
        assert_eq!(m.packet(Some(&eng), 0.03).0, mcw::START);
        m.on_answer(&answer(2, 0), 0.04);
        assert_eq!(m.packet(Some(&eng), 0.05).0, mcw::START);
        m.on_answer(&answer(3, 0), 0.06);
        // Engaged while launchsim's own ramp runs: neutral.
        assert_eq!(m.packet(Some(&eng), 0.07), (mcw::NEW_POSITION, [0.0; 6]));
        let act = sample(
            PlatformState::Active,
            [0.01, 0.02, 0.03, 0.04, 0.05, 0.06],
            0,
        );
        m.on_answer(&answer(3, 0), 0.08);
        let (w, d) = m.packet(Some(&act), 0.09);
        assert_eq!(w, mcw::NEW_POSITION);
        // FRD: roll, −pitch, −heave, surge, −yaw, −lateral.
        assert_eq!(d, [0.04, -0.05, -0.03, 0.01, -0.06, -0.02]);
        let braking = sample(PlatformState::Parking, [0.0; 6], 0);
        m.on_answer(&answer(3, 0), 0.10);
        assert_eq!(m.packet(Some(&braking), 0.11).0, mcw::NEW_POSITION);
        let down = sample(
            PlatformState::Parking,
            [0.0, 0.0, -0.01, 0.0, 0.0, 0.0],
            flags::DESCENDING,
        );
        assert_eq!(m.packet(Some(&down), 0.12).0, mcw::PARK);
        m.on_answer(&answer(7, 0), 0.13);
        assert_eq!(m.packet(Some(&down), 0.14).0, mcw::PARK);
        m.on_answer(&answer(1, 0), 0.15);
        assert_eq!(m.phase(), Phase::Idle);
        assert!(m.settled());
        assert_eq!(m.packet(Some(&parked), 0.16).0, mcw::NEW_POSITION);
    }

    #[test]
    fn a_park_during_launchsims_engage_ramp_parks_the_controller_from_neutral() {
        let mut m = MoogFsm::new(opts(), [false; 6]);
        m.on_answer(&answer(1, 0), 0.0);
        let eng = sample(PlatformState::Engaging, [0.0, 0.0, -0.1, 0.0, 0.0, 0.0], 0);
        assert_eq!(m.packet(Some(&eng), 0.0).0, mcw::START);
        m.on_answer(&answer(3, 0), 0.01);
        assert_eq!(m.packet(Some(&eng), 0.02), (mcw::NEW_POSITION, [0.0; 6]));
        // Parked from the ramp: soft stop below neutral, never followed.
        let soft = sample(PlatformState::Parking, [0.0, 0.0, -0.09, 0.0, 0.0, 0.0], 0);
        assert_eq!(m.packet(Some(&soft), 0.03), (mcw::PARK, [0.0; 6]));
    }

    #[test]
    fn an_estop_parks_the_controller_at_once() {
        let mut m = MoogFsm::new(opts(), [false; 6]);
        m.on_answer(&answer(1, 0), 0.0);
        let act = sample(PlatformState::Active, [0.0; 6], 0);
        m.packet(Some(&act), 0.0);
        m.on_answer(&answer(3, 0), 0.01);
        assert_eq!(m.packet(Some(&act), 0.02).0, mcw::NEW_POSITION);
        let e = sample(PlatformState::EStop, [0.01, 0.0, 0.0, 0.0, 0.0, 0.0], 0);
        assert_eq!(m.packet(Some(&e), 0.03).0, mcw::PARK);
    }

    #[test]
    fn faults_silence_garbage_and_timeouts_are_faults() {
        let act = sample(PlatformState::Active, [0.0; 6], 0);
        let engaged = |m: &mut MoogFsm| {
            m.on_answer(&answer(1, 0), 0.0);
            m.packet(Some(&act), 0.0);
            m.on_answer(&answer(3, 0), 0.0);
            m.packet(Some(&act), 0.0);
            assert_eq!(m.phase(), Phase::Engaged);
        };
        let mut m = MoogFsm::new(opts(), [false; 6]);
        engaged(&mut m);
        m.on_answer(&answer(8, 1), 0.1);
        assert_eq!(
            m.health(),
            (OutputHealth::Fault, OutputCause::ControllerFault)
        );
        assert_eq!(m.packet(Some(&act), 0.1).0, mcw::PARK);
        // Back when idle, clear and answering for a second.
        for k in 2..=11 {
            let t = k as f64 * 0.1;
            m.on_answer(&answer(1, 0), t);
            m.packet(None, t);
            assert_eq!(
                m.health().0,
                OutputHealth::Fault,
                "not before a second: {t}"
            );
        }
        m.on_answer(&answer(1, 0), 1.25);
        m.packet(None, 1.25);
        assert_eq!(m.health().0, OutputHealth::Ready);

        let mut m = MoogFsm::new(opts(), [false; 6]);
        engaged(&mut m);
        m.packet(Some(&act), 0.3);
        assert_eq!(m.health(), (OutputHealth::Fault, OutputCause::Silent));
        assert!(m.settled(), "nothing to wait for from a silent controller");

        let mut m = MoogFsm::new(opts(), [false; 6]);
        engaged(&mut m);
        m.on_answer(&[0u8; 13], 0.01);
        m.on_answer(&answer(5, 0), 0.02);
        assert_eq!(m.health().0, OutputHealth::Ready, "two of three");
        m.on_answer(&[1u8; 41], 0.03);
        assert_eq!(m.health(), (OutputHealth::Fault, OutputCause::Garbage));
        assert_eq!(m.answers.malformed, 3);

        let mut m = MoogFsm::new(opts(), [false; 6]);
        engaged(&mut m);
        m.on_answer(&answer(1, 0), 0.01);
        assert_eq!(
            m.health(),
            (OutputHealth::Fault, OutputCause::UnexpectedState)
        );

        let mut m = MoogFsm::new(opts(), [false; 6]);
        m.on_answer(&answer(1, 0), 0.0);
        m.packet(Some(&act), 0.0);
        for k in 1..30 {
            m.on_answer(&answer(2, 0), k as f64 * 0.2);
            m.packet(Some(&act), k as f64 * 0.2);
        }
        assert_eq!(
            m.health(),
            (OutputHealth::Fault, OutputCause::EngageTimeout)
        );

        let mut m = MoogFsm::new(opts(), [false; 6]);
        m.on_answer(&answer(1, 0), 0.0);
        m.packet(Some(&act), 0.0);
        let moved = sample(PlatformState::Active, [0.0, 0.0, 0.01, 0.0, 0.0, 0.0], 0);
        assert_eq!(m.packet(Some(&moved), 0.01).0, mcw::PARK);
        assert_eq!(m.health(), (OutputHealth::Fault, OutputCause::NotEngaged));
    }

    #[test]
    fn a_garbling_controller_does_not_flap_back_to_ready_while_parked() {
        let mut m = MoogFsm::new(opts(), [false; 6]);
        m.on_answer(&answer(1, 0), 0.0);
        let parked = sample(PlatformState::Parked, [0.0; 6], flags::PARKED);
        let mut health = Vec::new();
        for k in 0..400 {
            let t = k as f64 / 60.0;
            // Garbage in a row (a fault), then every other answer.
            if (60..70).contains(&k) || (k >= 70 && k % 2 == 0) {
                m.on_answer(&[0u8; 13], t);
            } else {
                m.on_answer(&answer(1, 0), t);
            }
            m.packet(Some(&parked), t);
            health.push(m.health().0);
        }
        let first = health
            .iter()
            .position(|h| *h == OutputHealth::Fault)
            .expect("faults");
        assert!(
            health[first..].iter().all(|h| *h == OutputHealth::Fault),
            "never ready again while it garbles"
        );
    }

    #[test]
    fn a_platform_moving_before_the_first_answer_is_a_fault() {
        let mut m = MoogFsm::new(opts(), [false; 6]);
        let eng = sample(PlatformState::Engaging, [0.0, 0.0, -0.1, 0.0, 0.0, 0.0], 0);
        assert_eq!(m.packet(Some(&eng), 0.0).0, mcw::PARK);
        assert_eq!(m.health(), (OutputHealth::Fault, OutputCause::NotEngaged));
    }

    #[test]
    fn a_controller_left_engaged_is_parked_first() {
        let mut m = MoogFsm::new(opts(), [false; 6]);
        m.on_answer(&answer(3, 0), 0.0);
        let parked = sample(PlatformState::Parked, [0.0; 6], flags::PARKED);
        assert_eq!(m.packet(Some(&parked), 0.0).0, mcw::PARK);
        assert_eq!(
            m.health(),
            (OutputHealth::Waiting, OutputCause::ControllerBusy)
        );
        m.on_answer(&answer(1, 0), 0.1);
        assert_eq!(m.phase(), Phase::Idle);
    }

    #[test]
    fn invert_and_the_heave_offset_apply() {
        let mut o = opts();
        o.frd = false;
        o.heave_offset_m = -0.2;
        let m = MoogFsm::new(o, [false, true, false, false, false, false]);
        let d = m.dofs(&[0.1, 0.2, 0.05, 0.0, 0.0, 0.0]);
        assert_eq!(d, [0.0, 0.0, (0.05f64 - 0.2) as f32, 0.1, 0.0, -0.2]);
    }
}
