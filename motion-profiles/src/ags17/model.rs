//! The AGS-17 as a [`Model`]: the coupled gun of [`super::gun`] stepped
//! through each tick with sub-steps chosen by phase (short while the gas
//! acts, longer while the bolt travels, longest with the bolt closed), every
//! event located inside them; the trigger held for as many rounds as fires
//! have asked for.
//!
//! # Trigger
//! [`Model::fire`] holds the trigger for one more round: a single `fire`
//! is a single shot; a program of `n` fires at the same time is a burst of
//! `n` (the profile's `burst-3`, `burst-5`, `burst-10`). The next round
//! fires the bolt's firing delay after it closes while the trigger is
//! held, so the rate of fire comes out of the bolt's motion.
//! A fire that would ask for more rounds than the box (and the chamber)
//! hold is refused (`NoRoundsLeft`); after a stoppage every fire is
//! refused until a reset. [`Model::abort`] releases the trigger: the round
//! in progress completes, no new one fires.
//!
//! # Output (REP-103, x downrange, y left, z up)
//! Accelerations are each tick's mean (velocity change over the tick that
//! ended at the frame's time): the bolt's rear-stop and closing blows are
//! velocity jumps and reach the cue only so.
//!
//! Truck and launcher are both the gun body on its tripod (one rigid body
//! in seed 003's model: body 1 includes the tripod; the ground under its
//! feet does not move), at its centre of mass; the platform's cueing point
//! (the gunner's shoulder) is the platform profile's lever arm. Firing
//! phase: 0 closed, no gas; 1 the gas acts; 2 the bolt recoils; 3 it
//! returns; 4 stopped (a stoppage, until reset).

use nalgebra::DMatrix;

use rt_core::cueing::geometry::{quaternion, specific_force};
use rt_core::frame::BodyKinematics;
use rt_core::model::{
    LinearisedModel, Mechanism, MechanismKind, Model, ModelOutput, ModelRefusal, RoundExit,
    StopKind, StopStrike, Stoppage, StoppageKind,
};

use super::cycle::event;
use super::gun::{Gun, GunState, Seat};
use super::mount::MountError;
use super::profile::{Ags17Profile, MAX_SUBSTEPS_PER_TICK};

use super::profile::MAX_EXITS;

/// The model cannot be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum Ags17BuildError {
    /// The tripod cannot carry the gun.
    #[error(transparent)]
    Mount(#[from] MountError),
    /// A tick could hold more rounds than its step reports.
    #[error(
        "a tick of {dt_ns} ns could hold more than {MAX_EXITS} rounds (bolt.firing_delay_s = {delay_s} s is the shortest cycle)"
    )]
    RoundsPerTick {
        /// The tick, ns.
        dt_ns: u64,
        /// The firing delay, s.
        delay_s: f64,
    },
    /// At this tick a sub-step would be repeated too often.
    #[error(
        "a tick of {dt_ns} ns holds {substeps:.0} sub-steps of {key} (at most {MAX_SUBSTEPS_PER_TICK}): a longer sub-step or a shorter tick"
    )]
    SubSteps {
        /// The tick, ns.
        dt_ns: u64,
        /// The `[integration]` key.
        key: &'static str,
        /// Sub-steps per tick.
        substeps: f64,
    },
}

/// The complete state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ags17State {
    /// The gun.
    pub gun: GunState,
    /// Rounds the trigger is still held for (not yet ignited).
    pub trigger: u32,
    /// Rounds ignited since the last reset.
    pub fired: u32,
    /// The present round's highest chamber pressure so far, Pa.
    pub peak_pa: f64,
    /// A stoppage ended the burst: fires are refused until a reset.
    pub stopped: bool,
    /// Since the last reset: the largest buffer force (at sub-step ends), N…
    pub peak_buffer_n: f64,
    /// …the bolt's longest travel, m…
    pub max_travel_m: f64,
    /// …and how often it struck the rear stop.
    pub rear_strikes: u32,
    /// The body's velocities at the last tick, for the tick's mean
    /// acceleration.
    pub last_qd: [f64; 6],
}

/// The AGS-17 model.
pub struct Ags17Model {
    gun: Gun,
    dt_ns: u64,
    dt_s: f64,
    /// Sub-steps: shot, cycle, rest, s.
    h: [f64; 3],
    s: Ags17State,
    exits: [Option<RoundExit>; MAX_EXITS],
    stoppage: Option<Stoppage>,
    /// The bolt's closings and feeds in the last tick, oldest first: one
    /// of each a round, and a tick holds at most [`MAX_EXITS`] rounds.
    mechanisms: [Option<Mechanism>; 2 * MAX_EXITS],
    /// Its rear-stop strikes in the last tick (one a round unless it
    /// rebounds from closing into a second recoil; beyond these, still
    /// counted in [`Ags17State::rear_strikes`]).
    strikes: [Option<StopStrike>; MAX_EXITS],
    names: [&'static str; 6],
}

/// The first free slot of a per-tick queue.
fn queue<T>(slots: &mut [Option<T>], item: T) {
    if let Some(slot) = slots.iter_mut().find(|x| x.is_none()) {
        *slot = Some(item);
    }
}

impl Ags17Model {
    /// Builds the model of a validated profile for ticks of `dt_ns`.
    pub fn new(p: &Ags17Profile, dt_ns: u64) -> Result<Self, Ags17BuildError> {
        for (key, us) in [
            ("integration.shot_step_us", p.integration.shot_step_us),
            ("integration.cycle_step_us", p.integration.cycle_step_us),
            ("integration.rest_step_us", p.integration.rest_step_us),
        ] {
            let substeps = dt_ns as f64 / (us * 1e3);
            if substeps > MAX_SUBSTEPS_PER_TICK {
                return Err(Ags17BuildError::SubSteps {
                    dt_ns,
                    key,
                    substeps,
                });
            }
        }
        let delay_s = p.bolt.firing_delay_s;
        if dt_ns as f64 * 1e-9 > delay_s * MAX_EXITS as f64 {
            return Err(Ags17BuildError::RoundsPerTick { dt_ns, delay_s });
        }
        let gun = p.build_gun(false)?;
        let us = 1e-6;
        let mut m = Self {
            s: Ags17State::default(),
            gun,
            dt_ns,
            dt_s: dt_ns as f64 * 1e-9,
            h: [
                p.integration.shot_step_us * us,
                p.integration.cycle_step_us * us,
                p.integration.rest_step_us * us,
            ],
            exits: [None; MAX_EXITS],
            stoppage: None,
            mechanisms: [None; 2 * MAX_EXITS],
            strikes: [None; MAX_EXITS],
            names: [
                "x gun body surge [m]",
                "y gun body sway [m]",
                "z gun body heave [m]",
                "θx gun body roll [rad]",
                "θy gun body pitch [rad]",
                "θz gun body yaw [rad]",
            ],
        };
        m.reset();
        Ok(m)
    }

    /// The gun.
    pub fn gun(&self) -> &Gun {
        &self.gun
    }

    /// Rounds left to fire: the box's and a seated one.
    fn rounds_left(&self) -> u32 {
        let g = &self.s.gun;
        g.in_box + u32::from(g.seat == Seat::Seated && !g.cycle.jammed)
    }

    fn phase(&self) -> u32 {
        let c = &self.s.gun.cycle;
        if self.s.stopped {
            4
        } else if c.gas_on {
            1
        } else if c.closed {
            0
        } else if c.returning {
            3
        } else {
            2
        }
    }

    /// The body's kinematics now; the accelerations are the means over
    /// the tick that ended now (the change of velocity over it, the
    /// impacts' jumps included): a sample of the equations of motion would
    /// miss the bolt's blows, which are velocity jumps, and catch the
    /// shot's millisecond peaks by chance.
    fn body(&self) -> BodyKinematics {
        let m = &self.s.gun.mount;
        let a: [f64; 6] = std::array::from_fn(|i| (m.qd[i] - self.s.last_qd[i]) / self.dt_s);
        let (roll, pitch, yaw) = (m.q[3], m.q[4], m.q[5]);
        let acc = [a[0], a[1], a[2]];
        BodyKinematics {
            position_m: [m.q[0], m.q[1], m.q[2]],
            orientation_xyzw: quaternion(roll, pitch, yaw),
            velocity_m_per_s: [m.qd[0], m.qd[1], m.qd[2]],
            angular_velocity_rad_per_s: [m.qd[3], m.qd[4], m.qd[5]],
            acceleration_m_per_s2: acc,
            angular_acceleration_rad_per_s2: [a[3], a[4], a[5]],
            specific_force_m_per_s2: specific_force(roll, pitch, yaw, acc),
        }
    }

    /// The sub-step for the present phase, not past `left` (s); with the
    /// bolt closed and the trigger held it ends on the ignition.
    fn substep(&self, left: f64) -> f64 {
        let c = &self.s.gun.cycle;
        let [shot, cycle, rest] = self.h;
        let h = if c.gas_on {
            shot
        } else if c.closed {
            if self.fires() {
                let wait = self.gun.cycle().bolt.firing_delay_s - c.closed_s;
                if wait > 0.0 { rest.min(wait) } else { shot }
            } else {
                rest
            }
        } else {
            cycle
        };
        h.min(left)
    }

    fn fires(&self) -> bool {
        self.s.trigger > 0 && !self.s.stopped
    }

    /// The gun's state as the grenade leaves, for its round event.
    fn exit(&self, offset_s: f64) -> RoundExit {
        let g = &self.s.gun;
        let geo = self.gun.geometry();
        let q = &g.mount.q;
        let qd = &g.mount.qd;
        // The muzzle: the grenade's seat plus its travel along the barrel.
        let e = [geo.elevation_rad.cos(), 0.0, geo.elevation_rad.sin()];
        let l = self.gun.cycle().round.travel_m;
        let r: [f64; 3] = std::array::from_fn(|i| geo.grenade_at_m[i] + l * e[i]);
        let w = [qd[3], qd[4], qd[5]];
        let v = [
            qd[0] + w[1] * r[2] - w[2] * r[1],
            qd[1] + w[2] * r[0] - w[0] * r[2],
            qd[2] + w[0] * r[1] - w[1] * r[0],
        ];
        let height = r[2] + q[2] + q[3] * r[1] - q[4] * r[0];
        let feet_z = self
            .gun
            .mount()
            .params()
            .feet
            .iter()
            .map(|f| f.at_m[2])
            .fold(f64::INFINITY, f64::min);
        RoundExit {
            round: self.s.fired,
            tube: 1,
            offset_ns: (offset_s * 1e9).round().clamp(1.0, self.dt_ns as f64) as u64,
            laid_elevation_rad: geo.elevation_rad,
            laid_traverse_rad: 0.0,
            // Pitch about +y lowers the muzzle; yaw about +z turns it left.
            elevation_rad: geo.elevation_rad - q[4],
            traverse_rad: -q[5],
            pitch_rate_rad_s: -qd[4],
            yaw_rate_rad_s: -qd[5],
            tip_velocity_m_s: v,
            height_m: (height - feet_z).max(0.0),
            muzzle_velocity_m_s: g.cycle.gas.v,
            peak_pressure_pa: self.s.peak_pa,
            time_in_bore_s: g.cycle.t - g.cycle.ignited_at,
        }
    }
}

impl Model for Ags17Model {
    type State = Ags17State;

    fn name(&self) -> &'static str {
        "ags17"
    }

    fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    fn step(&mut self, out: &mut ModelOutput) {
        self.exits = [None; MAX_EXITS];
        self.stoppage = None;
        self.mechanisms = [None; 2 * MAX_EXITS];
        self.strikes = [None; MAX_EXITS];
        let (t0, dt_ns) = (self.s.gun.cycle.t, self.dt_ns as f64);
        let offset = |t: f64| ((t - t0) * 1e9).round().clamp(1.0, dt_ns) as u64;
        let body = self.body();
        self.s.last_qd = self.s.gun.mount.qd;
        *out = ModelOutput {
            truck: body,
            launcher: body,
            shot_index: self.s.fired,
            firing_phase: self.phase(),
        };
        let mut left = self.dt_s;
        // Bounded: each pass advances by a sub-step (at most
        // MAX_SUBSTEPS_PER_TICK of them) or stops on an ignition or an exit
        // (a few a tick); the bound only guards the loop.
        for _ in 0..(4 * MAX_SUBSTEPS_PER_TICK as usize) {
            if left <= self.dt_s * 1e-12 {
                break;
            }
            let h = self.substep(left);
            let fire = self.fires();
            let (ev, used) = self.gun.advance(&mut self.s.gun, h, fire);
            left -= used;
            if ev & event::IGNITION != 0 {
                self.s.trigger = self.s.trigger.saturating_sub(1);
                self.s.fired += 1;
                self.s.peak_pa = self.s.gun.cycle.gas.p;
            }
            let c = &self.s.gun.cycle;
            if c.gas_on {
                self.s.peak_pa = self.s.peak_pa.max(c.gas.p);
            }
            if !c.closed {
                let f = self.gun.cycle().buffer.force(c.x, c.xd).abs();
                self.s.peak_buffer_n = self.s.peak_buffer_n.max(f);
                self.s.max_travel_m = self.s.max_travel_m.max(c.x);
            }
            let log = self.s.gun.cycle.log;
            // A closing and the next ignition in one sub-step: the closing
            // is the round before's.
            let round = self.s.fired - u32::from(ev & event::IGNITION != 0);
            if ev & event::REAR_STOP != 0 {
                self.s.rear_strikes += 1;
                queue(
                    &mut self.strikes,
                    StopStrike {
                        stop: StopKind::BoltRear,
                        speed_m_s: log.rear.1,
                        offset_ns: offset(log.rear.0),
                    },
                );
            }
            for (bit, kind, (at, speed), cycle_s) in [
                (event::FED, MechanismKind::RoundFed, log.fed, 0.0),
                (
                    event::CLOSED,
                    MechanismKind::BoltClosed,
                    log.closed,
                    log.cycle_s,
                ),
            ] {
                if ev & bit != 0 {
                    queue(
                        &mut self.mechanisms,
                        Mechanism {
                            kind,
                            round,
                            speed_m_s: speed,
                            cycle_s,
                            offset_ns: offset(at),
                        },
                    );
                }
            }
            if ev & event::MUZZLE_EXIT != 0 {
                let e = self.exit(self.dt_s - left);
                if let Some(slot) = self.exits.iter_mut().find(|x| x.is_none()) {
                    *slot = Some(e);
                }
            }
            if ev & (event::GRENADE_STUCK | event::STOPPAGE | event::SHORT_RECOIL) != 0
                && !self.s.stopped
            {
                self.s.stopped = true;
                self.s.trigger = 0;
                self.stoppage = Some(Stoppage {
                    round: self.s.fired,
                    kind: if ev & event::GRENADE_STUCK != 0 {
                        StoppageKind::ProjectileStuck
                    } else if ev & event::SHORT_RECOIL != 0 {
                        StoppageKind::ShortRecoil
                    } else {
                        StoppageKind::BoltStalled
                    },
                    offset_ns: ((self.dt_s - left) * 1e9).round().max(1.0) as u64,
                });
            }
        }
    }

    fn fire(&mut self) -> Result<(), ModelRefusal> {
        if self.s.stopped {
            return Err(ModelRefusal::Stoppage);
        }
        if self.s.trigger >= self.rounds_left() {
            return Err(ModelRefusal::NoRoundsLeft);
        }
        self.s.trigger += 1;
        Ok(())
    }

    fn abort(&mut self) {
        self.s.trigger = 0;
    }

    fn reset(&mut self) {
        self.s = Ags17State {
            gun: self.gun.loaded(),
            ..Ags17State::default()
        };
        self.exits = [None; MAX_EXITS];
        self.stoppage = None;
        self.mechanisms = [None; 2 * MAX_EXITS];
        self.strikes = [None; MAX_EXITS];
    }

    fn take_round_exit(&mut self) -> Option<RoundExit> {
        self.exits.iter_mut().find_map(Option::take)
    }

    fn take_stoppage(&mut self) -> Option<Stoppage> {
        self.stoppage.take()
    }

    fn take_stop_strike(&mut self) -> Option<StopStrike> {
        self.strikes.iter_mut().find_map(Option::take)
    }

    fn take_mechanism(&mut self) -> Option<Mechanism> {
        self.mechanisms.iter_mut().find_map(Option::take)
    }

    fn state(&self) -> Ags17State {
        self.s
    }

    fn restore(&mut self, state: &Ags17State) {
        self.s = *state;
    }

    fn state_is_finite(&self) -> bool {
        let g = &self.s.gun;
        let c = &g.cycle;
        g.mount.q.iter().chain(&g.mount.qd).all(|v| v.is_finite())
            && [
                c.x,
                c.xd,
                c.gas.p,
                c.gas.v,
                c.gas.l,
                c.gas.z,
                c.gas.gas_kg,
                self.s.peak_pa,
            ]
            .iter()
            .all(|v| v.is_finite())
    }

    /// The gun body on its tripod and the ground with the bolt closed and
    /// a round seated (bilateral feet: about equilibrium every foot is
    /// loaded, so the unilateral law is the same there).
    fn linearised(&self) -> LinearisedModel {
        let (c, k) = self.gun.mount().damping_stiffness();
        let m = self.gun.closed_mass_matrix();
        let dm = |a: &nalgebra::Matrix6<f64>| DMatrix::from_fn(6, 6, |i, j| a[(i, j)]);
        LinearisedModel {
            coordinates: self.names.iter().map(|s| s.to_string()).collect(),
            mass: dm(&m),
            damping: dm(&c),
            stiffness: dm(&k),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Ags17Model {
        let crate::ModelProfile::Ags17(p) = crate::load("ags17").expect("ags17").model else {
            panic!("not ags17")
        };
        Ags17Model::new(&p, 1_000_000).expect("model")
    }

    /// Steps `ticks`, calling `each(tick, model)` first; the exits' rounds.
    fn run(m: &mut Ags17Model, ticks: u64, mut each: impl FnMut(u64, &mut Ags17Model)) -> Vec<u32> {
        let mut out = ModelOutput::default();
        let mut rounds = Vec::new();
        for t in 0..ticks {
            each(t, m);
            m.step(&mut out);
            while let Some(e) = m.take_round_exit() {
                rounds.push(e.round);
            }
        }
        rounds
    }

    /// Each round's ignition tick and offset, and the bolt's steps, over
    /// `ticks` after `fires` fires.
    fn burst(fires: u32, ticks: u64) -> (Vec<f64>, Vec<(u64, Mechanism)>, Vec<StopStrike>) {
        let mut m = model();
        for _ in 0..fires {
            m.fire().expect("room in the box");
        }
        let (mut out, mut ignitions, mut steps, mut strikes) =
            (ModelOutput::default(), Vec::new(), Vec::new(), Vec::new());
        for t in 0..ticks {
            m.step(&mut out);
            while let Some(e) = m.take_round_exit() {
                ignitions.push((t * 1_000_000 + e.offset_ns) as f64 * 1e-9 - e.time_in_bore_s);
            }
            while let Some(x) = m.take_mechanism() {
                steps.push((t, x));
            }
            while let Some(x) = m.take_stop_strike() {
                strikes.push(x);
            }
        }
        (ignitions, steps, strikes)
    }

    #[test]
    fn each_round_feeds_then_closes_and_a_single_shot_knows_its_cycle() {
        let (ign, steps, strikes) = burst(3, 600);
        assert_eq!(ign.len(), 3);
        let kinds: Vec<(MechanismKind, u32)> =
            steps.iter().map(|(_, x)| (x.kind, x.round)).collect();
        use MechanismKind::{BoltClosed as C, RoundFed as F};
        assert_eq!(kinds, vec![(F, 1), (C, 1), (F, 2), (C, 2), (F, 3), (C, 3)]);
        // A closing's cycle is the burst's interval: the next ignition
        // follows it by the firing delay (to the tick's nanosecond).
        for (i, (_, x)) in steps
            .iter()
            .filter(|(_, x)| x.kind == C)
            .enumerate()
            .take(2)
        {
            assert!(
                (x.cycle_s - (ign[i + 1] - ign[i])).abs() < 2e-9,
                "{x:?} {ign:?}"
            );
        }
        // A single shot's cycle: the same number as a burst's first.
        let (one, steps1, _) = burst(1, 300);
        assert_eq!(one.len(), 1);
        let closed: Vec<_> = steps1.iter().filter(|(_, x)| x.kind == C).collect();
        assert_eq!(closed.len(), 1);
        assert!((closed[0].1.cycle_s - (ign[1] - ign[0])).abs() < 1e-9);
        assert!(closed[0].1.cycle_s.is_finite() && closed[0].1.speed_m_s > 0.0);
        // Every strike of the rear stop is the bolt's, one per counted strike.
        assert!(
            strikes
                .iter()
                .all(|s| s.stop == StopKind::BoltRear && s.speed_m_s > 0.0)
        );
    }

    #[test]
    fn fires_hold_the_trigger_and_abort_releases_it_after_the_round_in_progress() {
        let mut m = model();
        for _ in 0..10 {
            m.fire().expect("room in the box");
        }
        // Abort 50 ms in: round 1 is in its cycle; it completes, no other fires.
        let rounds = run(&mut m, 1000, |t, m| {
            if t == 50 {
                m.abort()
            }
        });
        assert_eq!(rounds, vec![1]);
        assert!(m.state().gun.cycle.closed, "the bolt closed again");
        // A single fire is a single shot.
        let rounds = run(&mut m, 500, |t, m| {
            if t == 0 {
                m.fire().expect("fire");
            }
        });
        assert_eq!(rounds, vec![2]);
    }

    #[test]
    fn the_box_limits_the_trigger_and_a_reset_refills_it() {
        let mut m = model();
        for _ in 0..29 {
            m.fire().expect("29 rounds");
        }
        assert_eq!(m.fire(), Err(ModelRefusal::NoRoundsLeft));
        let rounds = run(&mut m, 3600, |_, _| {});
        assert_eq!(rounds, (1..=29).collect::<Vec<u32>>());
        assert_eq!(m.fire(), Err(ModelRefusal::NoRoundsLeft), "empty");
        assert_eq!(m.phase(), 0);
        m.reset();
        assert_eq!(m.fire(), Ok(()));
    }
}
