//! The WW-4 as a [`Model`]: the system of [`super::system`] stepped through
//! each tick in fixed sub-steps, every event located inside them.
//!
//! # Firing
//! Each [`Model::fire`] asks for one more rocket (a program of `n` fires is
//! a salvo of `n`). The module's fire control ignites the next loaded tube
//! (the profile's firing order) once the guide is clear of the last rocket
//! and the salvo's interval has passed since the last ignition, the
//! ignition landing on its time inside the tick. A fire beyond the rockets
//! left is refused (`NoRoundsLeft`); a rocket that will not leave the guide
//! is a [`Stoppage`] (`ProjectileStuck`) and fires are refused until a
//! reset. [`Model::abort`] cancels the rockets not yet ignited.
//!
//! # Output (REP-103: x forward, y left, z up)
//! `truck` is the module's platform (the body the launcher stands on, as
//! the BM-21's truck), `launcher` the guide; positions and attitudes from
//! static equilibrium (a nose-up pitch is a negative REP-103 pitch),
//! accelerations the tick's means (the exit's jump in acceleration falls
//! inside a tick). The carrier's own motion is the input: it reaches the
//! frame through the mounts. Firing phase: 0 none, 1 held by the detent, 2
//! on the guide, 3 stuck.

use nalgebra::DMatrix;

use rt_core::cueing::geometry::{quaternion, specific_force};
use rt_core::frame::BodyKinematics;
use rt_core::model::{
    LinearisedModel, Model, ModelOutput, ModelRefusal, RoundExit, StopKind, StopStrike, Stoppage,
    StoppageKind,
};

use super::isolation::{Gains, IsolationMode};
use super::launcher::{A, B, Y};
use super::system::{Exit, SysState, System, event};

/// The complete state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ww4State {
    /// The system.
    pub sys: SysState,
    /// Rockets asked for, not yet ignited.
    pub queued: u32,
    /// Rockets ignited since the last reset.
    pub fired: u32,
    /// The last ignition's time, s.
    pub last_ignition_s: f64,
    /// A rocket will not leave: fires refused until a reset.
    pub stopped: bool,
    /// The platform's and the guide's rates at the last tick (ẏ, ȧ, α̇),
    /// for the tick's mean accelerations.
    pub last_rates: [f64; 3],
}

/// The WW-4 model.
pub struct Ww4Model {
    sys: System,
    dt_ns: u64,
    dt_s: f64,
    h_s: f64,
    interval_s: f64,
    pivot_height_m: f64,
    s: Ww4State,
    exit: Option<RoundExit>,
    stoppage: Option<Stoppage>,
    /// The end stops struck in the last tick, oldest first (at most
    /// [`STRIKES_PER_TICK`]: a contact lasts milliseconds).
    strikes: [Option<StopStrike>; STRIKES_PER_TICK],
}

/// End-stop strikes one tick reports at most (a strike is a contact that
/// lasts milliseconds: two mounts cannot strike more often in one tick).
pub const STRIKES_PER_TICK: usize = 4;

impl Ww4Model {
    /// The model of `sys` for ticks of `dt_ns`, sub-steps of `h_s`, the
    /// salvo's least interval `interval_s`, the pivot `pivot_height_m`
    /// above the ground.
    pub fn new(sys: System, dt_ns: u64, h_s: f64, interval_s: f64, pivot_height_m: f64) -> Self {
        let mut m = Self {
            s: Ww4State {
                sys: sys.at_rest(),
                queued: 0,
                fired: 0,
                last_ignition_s: f64::NEG_INFINITY,
                stopped: false,
                last_rates: [0.0; 3],
            },
            sys,
            dt_ns,
            dt_s: dt_ns as f64 * 1e-9,
            h_s,
            interval_s,
            pivot_height_m,
            exit: None,
            stoppage: None,
            strikes: [None; STRIKES_PER_TICK],
        };
        m.reset();
        m
    }

    /// The system.
    pub fn system(&self) -> &System {
        &self.sys
    }

    /// Switches the mounts' mode and gains at this tick boundary (the
    /// caller has checked the gains: [`super::stability::check`]).
    pub fn switch_isolation(&mut self, mode: IsolationMode, gains: [Gains; 2]) {
        self.s.sys.mode = mode;
        self.s.sys.gains = gains;
    }

    fn rates(&self) -> [f64; 3] {
        let q = &self.s.sys.qd;
        [q[Y], q[A], q[A] + q[B]]
    }

    fn phase(&self) -> u32 {
        match self.s.sys.active {
            _ if self.s.stopped => 3,
            None => 0,
            Some(a) if !a.released => 1,
            Some(_) => 2,
        }
    }

    /// A body at `z` m heave, `pitch_up` rad nose-up, with its rates.
    fn body(&self, z: f64, pitch_up: f64, zd: f64, wd: f64, a: [f64; 2]) -> BodyKinematics {
        let acc = [0.0, 0.0, a[0]];
        BodyKinematics {
            position_m: [0.0, 0.0, z],
            orientation_xyzw: quaternion(0.0, -pitch_up, 0.0),
            velocity_m_per_s: [0.0, 0.0, zd],
            angular_velocity_rad_per_s: [0.0, -wd, 0.0],
            acceleration_m_per_s2: acc,
            angular_acceleration_rad_per_s2: [0.0, -a[1], 0.0],
            specific_force_m_per_s2: specific_force(0.0, -pitch_up, 0.0, acc),
        }
    }

    fn output(&self) -> ModelOutput {
        let s = &self.s.sys;
        let r = self.rates();
        let mean: [f64; 3] = std::array::from_fn(|i| (r[i] - self.s.last_rates[i]) / self.dt_s);
        // The guide's pivot: the platform's point o moved by y and a.
        let o = self.sys.params().launcher.pivot_m;
        let (sa, ca) = s.q[A].sin_cos();
        let lift = s.q[Y] + sa * o[0] + (ca - 1.0) * o[1];
        let lift_rate = s.qd[Y] + s.qd[A] * (ca * o[0] - sa * o[1]);
        ModelOutput {
            truck: self.body(s.q[Y], s.q[A], s.qd[Y], s.qd[A], [mean[0], mean[1]]),
            launcher: self.body(lift, s.q[A] + s.q[B], lift_rate, r[2], [mean[0], mean[2]]),
            shot_index: self.s.fired,
            firing_phase: self.phase(),
        }
    }

    fn round_exit(&self, x: &Exit, offset_s: f64) -> RoundExit {
        let e = [x.elevation_rad.cos(), x.elevation_rad.sin()];
        // The guide's own velocity where the rocket leaves it.
        let tip = [
            x.velocity_m_s[0] - x.relative_speed_m_s * e[0],
            x.velocity_m_s[1] - x.relative_speed_m_s * e[1],
        ];
        RoundExit {
            round: self.s.fired,
            tube: x.tube as u32 + 1,
            offset_ns: (offset_s * 1e9).round().clamp(1.0, self.dt_ns as f64) as u64,
            laid_elevation_rad: self.sys.params().launcher.elevation_rad,
            laid_traverse_rad: 0.0,
            elevation_rad: x.elevation_rad,
            traverse_rad: 0.0,
            pitch_rate_rad_s: x.pitch_rate_rad_s,
            yaw_rate_rad_s: 0.0,
            tip_velocity_m_s: [tip[0], 0.0, tip[1]],
            // `position_m` is from the platform's centre of mass at rest,
            // the pivot `pivot_m[1]` above it; the ground is
            // `pivot_height_m` below the pivot.
            height_m: (self.pivot_height_m + x.position_m[1]
                - self.sys.params().launcher.pivot_m[1])
                .max(0.0),
            muzzle_velocity_m_s: x.relative_speed_m_s,
            peak_pressure_pa: 0.0,
            time_in_bore_s: x.time_on_guide_s,
        }
    }

    /// Ignites a queued rocket if the guide is clear and the interval has
    /// passed; returns the time to wait (s, from now) otherwise.
    fn ignite_due(&mut self) -> f64 {
        let s = &mut self.s;
        if s.queued == 0 || s.stopped || s.sys.active.is_some() {
            return f64::INFINITY;
        }
        let wait = s.last_ignition_s + self.interval_s - s.sys.t;
        if wait > 1e-12 {
            return wait;
        }
        if self.sys.ignite(&mut s.sys) {
            s.queued -= 1;
            s.fired += 1;
            s.last_ignition_s = s.sys.t;
        } else {
            s.queued = 0;
        }
        f64::INFINITY
    }
}

impl Model for Ww4Model {
    type State = Ww4State;

    fn name(&self) -> &'static str {
        "ww4"
    }

    fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    fn step(&mut self, out: &mut ModelOutput) {
        self.exit = None;
        self.stoppage = None;
        self.strikes = [None; STRIKES_PER_TICK];
        *out = self.output();
        self.s.last_rates = self.rates();
        let mut left = self.dt_s;
        // Bounded: each pass is a sub-step or ends on an ignition.
        for _ in 0..(4.0 * self.dt_s / self.h_s) as usize + 8 {
            if left <= self.dt_s * 1e-12 {
                break;
            }
            let wait = self.ignite_due();
            let h = self.h_s.min(left).min(if wait > 0.0 { wait } else { left });
            let (ev, x, used, speeds) = self.sys.step(&mut self.s.sys, h);
            left -= used;
            for (mount, bit) in [event::STOP_FRONT, event::STOP_REAR]
                .into_iter()
                .enumerate()
            {
                if ev & bit != 0
                    && let Some(slot) = self.strikes.iter_mut().find(|s| s.is_none())
                {
                    *slot = Some(StopStrike {
                        stop: StopKind::MountTravel { mount: mount as u8 },
                        speed_m_s: speeds[mount],
                        offset_ns: ((self.dt_s - left) * 1e9).round().max(1.0) as u64,
                    });
                }
            }
            if let Some(x) = x {
                self.exit = Some(self.round_exit(&x, self.dt_s - left));
            }
            if ev & event::STUCK != 0 && !self.s.stopped {
                self.s.stopped = true;
                self.s.queued = 0;
                self.stoppage = Some(Stoppage {
                    round: self.s.fired,
                    kind: StoppageKind::ProjectileStuck,
                    offset_ns: ((self.dt_s - left) * 1e9).round().max(1.0) as u64,
                });
            }
        }
    }

    fn fire(&mut self) -> Result<(), ModelRefusal> {
        if self.s.stopped {
            return Err(ModelRefusal::Stoppage);
        }
        let left = self.s.sys.loaded.count_ones() - u32::from(self.s.sys.active.is_some());
        if self.s.queued >= left {
            return Err(ModelRefusal::NoRoundsLeft);
        }
        self.s.queued += 1;
        Ok(())
    }

    fn abort(&mut self) {
        self.s.queued = 0;
    }

    fn reset(&mut self) {
        let mode = self.s.sys.mode;
        let gains = self.s.sys.gains;
        self.s = Ww4State {
            sys: self.sys.at_rest(),
            queued: 0,
            fired: 0,
            last_ignition_s: f64::NEG_INFINITY,
            stopped: false,
            last_rates: [0.0; 3],
        };
        // The mounts keep the mode and gains the instructor chose.
        self.s.sys.mode = mode;
        self.s.sys.gains = gains;
        self.exit = None;
        self.stoppage = None;
    }

    fn set_isolation(
        &mut self,
        setting: &rt_core::command::IsolationSetting,
    ) -> Result<(), ModelRefusal> {
        let Some(mode) = IsolationMode::from_code(setting.mode) else {
            return Err(ModelRefusal::UnknownIsolationMode { mode: setting.mode });
        };
        let gains = setting
            .gains()
            .map_or(self.s.sys.gains, super::isolation::device_gains);
        self.switch_isolation(mode, gains);
        Ok(())
    }

    fn take_round_exit(&mut self) -> Option<RoundExit> {
        self.exit.take()
    }

    fn take_stoppage(&mut self) -> Option<Stoppage> {
        self.stoppage.take()
    }

    fn take_stop_strike(&mut self) -> Option<StopStrike> {
        let first = self.strikes.iter_mut().find(|s| s.is_some())?;
        first.take()
    }

    fn state(&self) -> Ww4State {
        self.s
    }

    fn restore(&mut self, state: &Ww4State) {
        self.s = *state;
    }

    fn state_is_finite(&self) -> bool {
        let s = &self.s.sys;
        s.q.iter()
            .chain(s.qd.iter())
            .chain(&s.u)
            .all(|v| v.is_finite())
            && s.t.is_finite()
    }

    /// The launcher (platform heave and pitch, the guide on its joint) at
    /// rest with the pack full, linearised about static equilibrium in the
    /// mounts' present mode (passive: the Voigt-Kelvin mounts; active: the
    /// ideal servo's equivalent stiffness and damping).
    fn linearised(&self) -> LinearisedModel {
        let s = {
            let mut s = self.sys.at_rest();
            s.mode = self.s.sys.mode;
            s.gains = self.s.sys.gains;
            s
        };
        let coords = [Y, A, B];
        let m = self.mass_at_rest();
        // The active mount's equivalent is the ideal servo's (a lagging
        // servo's stroke is a state of its own, not a coordinate here).
        let mut p = self.sys.params().clone();
        p.servo.time_constant_s = 0.0;
        p.carrier = super::carrier::CarrierInput::Standing;
        let ideal = System::new(p).unwrap_or_else(|_| self.sys.clone());
        // M q̈ = Q − h: at rest h is second order in the rates, so the
        // linear forces are M q̈ of the perturbed states.
        let force = |q: &SysState| -> [f64; 3] {
            let (_, qdd, _) = ideal.state_rates(q);
            let f = m * nalgebra::Vector3::new(qdd[Y], qdd[A], qdd[B]);
            [f[0], f[1], f[2]]
        };
        let (eq, ev) = (1e-6, 1e-5);
        let mut k = DMatrix::zeros(3, 3);
        let mut c = DMatrix::zeros(3, 3);
        for (j, &cj) in coords.iter().enumerate() {
            for (scale, target, pos) in [(eq, &mut k, true), (ev, &mut c, false)] {
                let (mut hi, mut lo) = (s, s);
                if pos {
                    hi.q[cj] += scale;
                    lo.q[cj] -= scale;
                } else {
                    hi.qd[cj] += scale;
                    lo.qd[cj] -= scale;
                }
                let (fh, fl) = (force(&hi), force(&lo));
                for i in 0..3 {
                    target[(i, j)] = -(fh[i] - fl[i]) / (2.0 * scale);
                }
            }
        }
        LinearisedModel {
            coordinates: vec![
                "y platform heave [m]".into(),
                "a platform pitch [rad]".into(),
                "b guide on its joint [rad]".into(),
            ],
            mass: DMatrix::from_fn(3, 3, |i, j| m[(i, j)]),
            damping: c,
            stiffness: k,
        }
    }
}

impl Ww4Model {
    /// The launcher's 3×3 mass matrix at rest, the pack full.
    fn mass_at_rest(&self) -> nalgebra::Matrix3<f64> {
        let m = self.sys.rest_mass_matrix();
        m.fixed_view::<3, 3>(0, 0).into_owned()
    }
}
