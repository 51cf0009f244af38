//! The free-bolt automatic cycle (seed 003, Fig. 12), along the barrel:
//! the round's gas ([`super::ballistics`]) and the bolt with its return
//! spring, hydraulic buffer ([`super::buffer`]) and the feed, integrated
//! together with the events located inside the step.
//!
//! # The bolt's equation (not printed in the paper: derived)
//! With `x` the bolt's travel from the closed position (rearwards
//! positive) and `a` the barrel's own acceleration along its axis
//! (forwards positive), the bolt's relative motion obeys
//!
//! ```text
//! m_b ẍ = p S_b − (F_0 + c x) + F_h(x, ẋ) − F_f(x, ẋ) − μ sgn(ẋ) + m_b a
//! ```
//!
//! the gas on the case base while the after-effect lasts, the return
//! spring (preload `F_0`, rate `c`), the buffer's force (against `ẋ`), the
//! feed's resistance over its segment of the stroke (the working links of
//! Fig. 12 box 4, reduced to the bolt: a force against the motion,
//! `assumed:` constant over the segment, on the return stroke), a Coulomb
//! friction `μ`, and the inertial force of the barrel's acceleration.
//!
//! # The events (Fig. 12 boxes 6-8)
//! Located inside the step by bisection on the step length: the propellant
//! burns out (`z = 1`), the grenade starts (`p = p0`), it leaves the muzzle
//! (`l = l_d`), the after-effect ends (`p` down to `after_effect_end_pa`:
//! the case no longer pushes the bolt), the bolt reaches the rear stop (its
//! velocity reversed times the restitution `e_r`: Fig. 12 box 7), it enters
//! and leaves the feed segment, its velocity changes sign (friction), and it
//! closes (velocity times `e_f`; at rest it is closed). The next round is
//! ignited `firing_delay_s` after the bolt has closed, if the trigger is
//! held and the box has rounds: the rate of fire comes out of the bolt's
//! motion.

use super::ballistics::{Gas, InteriorParams};
use super::buffer::BufferParams;

/// The bolt and what acts on it besides the gas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoltParams {
    /// Bolt mass m_b (with the parts moving with it), kg.
    pub mass_kg: f64,
    /// Travel to the rear stop, m.
    pub stroke_m: f64,
    /// Return spring's force at the closed bolt F_0, N.
    pub spring_preload_n: f64,
    /// Return spring's rate c, N/m.
    pub spring_rate_n_per_m: f64,
    /// Restitution at the rear stop e_r.
    pub rear_restitution: f64,
    /// Restitution when the bolt closes e_f.
    pub front_restitution: f64,
    /// Coulomb friction μ, N.
    pub friction_n: f64,
    /// The feed's segment of the return stroke (from, to: travel, m).
    pub feed_m: (f64, f64),
    /// The feed's resistance over it, N.
    pub feed_n: f64,
    /// From the bolt closing to the next ignition, s.
    pub firing_delay_s: f64,
    /// Bolt travel at which the case leaves the chamber and the breech is
    /// open, m: gas still behind a grenade in the bore vents there.
    pub breech_open_m: f64,
    /// Pressure at which the after-effect ends, Pa.
    pub after_effect_end_pa: f64,
    /// Below this speed a bolt at the front counts as closed, m/s.
    pub closed_speed_m_s: f64,
}

/// The whole state along the barrel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CycleState {
    /// The round being fired (if its gas still acts).
    pub gas: Gas,
    /// The gas acts on the bolt.
    pub gas_on: bool,
    /// Bolt travel x, m.
    pub x: f64,
    /// Bolt velocity ẋ, m/s (rearwards positive).
    pub xd: f64,
    /// The bolt is closed and at rest.
    pub closed: bool,
    /// Time since the bolt closed, s (for the firing delay).
    pub closed_s: f64,
    /// Time, s.
    pub t: f64,
    /// When the last round was ignited, s.
    pub ignited_at: f64,
    /// The bolt has turned back since the last ignition.
    pub returning: bool,
    /// A stoppage or a stuck grenade ended the automatic's work.
    pub jammed: bool,
    /// The bolt's longest travel since the last ignition, m (a recoil
    /// short of the feed feeds no round).
    pub travel_m: f64,
    /// The bolt's last steps, for the model's events.
    pub log: BoltLog,
}

/// When the bolt last struck the rear stop, closed and fed a round, and
/// how fast it was (the speeds before the impact), s and m/s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoltLog {
    /// The last rear-stop strike: time, speed.
    pub rear: (f64, f64),
    /// The last closing: time, speed.
    pub closed: (f64, f64),
    /// The last closing's cycle: its round's ignition to the moment the
    /// next may fire (the firing delay after the closing), s.
    pub cycle_s: f64,
    /// The last round fed: time, speed.
    pub fed: (f64, f64),
}

/// What happened in a step (bits).
pub mod event {
    /// A round was ignited.
    pub const IGNITION: u32 = 1;
    /// The grenade started moving.
    pub const SHOT_START: u32 = 1 << 1;
    /// The propellant burnt out.
    pub const BURNOUT: u32 = 1 << 2;
    /// The grenade left the muzzle.
    pub const MUZZLE_EXIT: u32 = 1 << 3;
    /// The after-effect ended.
    pub const GAS_END: u32 = 1 << 4;
    /// The bolt struck the rear stop.
    pub const REAR_STOP: u32 = 1 << 5;
    /// The bolt closed.
    pub const CLOSED: u32 = 1 << 6;
    /// The grenade did not leave the bore: the charge burnt out before it
    /// started, it stopped in the bore, or the bolt opened the breech
    /// before it left — a named failure, the burst ends.
    pub const GRENADE_STUCK: u32 = 1 << 7;
    /// The returning bolt stalled before closing: a stoppage, the burst ends.
    pub const STOPPAGE: u32 = 1 << 8;
    /// The bolt closed from a recoil too short to feed the next round: a
    /// stoppage, the burst ends.
    pub const SHORT_RECOIL: u32 = 1 << 9;
    /// The chamber pressure peaked.
    pub const PEAK: u32 = 1 << 10;
    /// The returning bolt left the feed's segment having travelled past
    /// it: the next round is fed.
    pub const FED: u32 = 1 << 11;
}

/// How many event functions [`CycleParams::guards`] gives.
pub(super) const GUARDS: usize = 13;

/// The cycle's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleParams {
    /// The round.
    pub round: InteriorParams,
    /// The buffer.
    pub buffer: BufferParams,
    /// The bolt.
    pub bolt: BoltParams,
    /// Igniter pressure, Pa (the gas's start: [`InteriorParams::ignition`]).
    pub ignition_pa: f64,
}

impl CycleParams {
    /// The force on the bolt along the barrel (rearwards positive): the gas
    /// while it acts, spring, buffer, feed, friction, and `m_b a_axis`. The
    /// feed and the friction follow the stroke's mode (recoil, or return
    /// once the bolt has turned), not the velocity's sign, so that the
    /// right-hand side is smooth inside a mode and the turn is an event.
    pub(super) fn bolt_force(&self, s: &CycleState, a_axis: f64) -> f64 {
        let b = &self.bolt;
        let gas = if s.gas_on {
            s.gas.p * self.round.breech_area_m2
        } else {
            0.0
        };
        let spring = b.spring_preload_n + b.spring_rate_n_per_m * s.x;
        let in_feed = s.x > b.feed_m.0 && s.x < b.feed_m.1;
        // Against the return (forwards) motion; against the recoil.
        let (feed, friction) = if s.returning {
            (if in_feed { b.feed_n } else { 0.0 }, b.friction_n)
        } else {
            (0.0, -b.friction_n)
        };
        gas - spring + self.buffer.force(s.x, s.xd) + feed + friction + b.mass_kg * a_axis
    }

    /// Whether the bolt, at rest at its travel `x` with the gas gone, can
    /// start its return: the spring (and `m_b a_axis` along the barrel)
    /// beats the feed's and the friction's resistance.
    pub(super) fn can_return(&self, x: f64, a_axis: f64) -> bool {
        let at_rest = CycleState {
            x,
            returning: true,
            ..CycleState::default()
        };
        self.bolt_force(&at_rest, a_axis) < 0.0
    }

    /// The event functions of `s`: each is negative before its event and
    /// reaches 0 at it: shot start, burnout, muzzle exit, end of the
    /// after-effect, rear stop, closing, the feed's two ends on the return
    /// stroke and the bolt's velocity turning (where forces jump), the
    /// grenade stopping in the bore, the returning bolt stalling, the
    /// breech opening with the grenade in the bore, the pressure's peak.
    pub(super) fn guards(&self, s: &CycleState) -> [f64; GUARDS] {
        let g = &s.gas;
        let on = s.gas_on;
        let b = &self.bolt;
        let never = -1.0;
        [
            if on && !g.moving {
                g.p - self.round.shot_start_pa
            } else {
                never
            },
            if on && !g.burnt { g.z - 1.0 } else { never },
            if on && g.moving && !g.exited {
                g.l - self.round.travel_m
            } else {
                never
            },
            if on && g.exited {
                b.after_effect_end_pa - g.p
            } else {
                never
            },
            if !s.closed { s.x - b.stroke_m } else { never },
            if !s.closed { -s.x } else { never },
            b.feed_m.1 - s.x,
            b.feed_m.0 - s.x,
            // The recoil ends: the bolt turns.
            if !s.closed && !s.returning && !s.jammed {
                -s.xd
            } else {
                never
            },
            // The grenade stops in the bore.
            if on && g.moving && !g.exited {
                -g.v
            } else {
                never
            },
            // The returning bolt stalls (gas gone, moving forwards, stops).
            if s.returning && !s.closed && !on && !s.jammed {
                s.xd
            } else {
                never
            },
            // The breech opens with the grenade still in the bore.
            if on && !g.exited {
                s.x - b.breech_open_m
            } else {
                never
            },
            // The chamber pressure peaks (ṗ falls to 0), for the round's
            // peak pressure exactly, not as sampled.
            if on && !g.peaked {
                -self.round.rates(g, s.x, s.xd, 0.0).p
            } else {
                never
            },
        ]
    }
}

/// Fixtures shared by the tests of the automatic's parts.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::super::ballistics::fixtures::round;
    use super::super::buffer::{BufferParams, Oil};
    use super::{BoltParams, CycleParams};

    /// A cycle of the AGS-17's class (test fixtures, not the calibrated
    /// profile).
    pub(crate) fn params() -> CycleParams {
        CycleParams {
            round: round(),
            buffer: BufferParams {
                oil: Oil::SteolM,
                piston_area_m2: 2.0e-4,
                groove_area_m2: 6.0e-6,
                hole_area_m2: 2.0e-6,
                section1_m: 0.03,
                section2_m: 0.05,
                drag_recoil: 1.5,
                drag_return: 1.5,
                area_scale: 1.0,
            },
            bolt: BoltParams {
                mass_kg: 1.6,
                stroke_m: 0.09,
                spring_preload_n: 150.0,
                spring_rate_n_per_m: 2500.0,
                rear_restitution: 0.3,
                front_restitution: 0.0,
                friction_n: 5.0,
                feed_m: (0.01, 0.03),
                feed_n: 40.0,
                firing_delay_s: 0.002,
                breech_open_m: 0.05,
                after_effect_end_pa: 0.2e6,
                closed_speed_m_s: 0.05,
            },
            ignition_pa: 2.0e6,
        }
    }
}
