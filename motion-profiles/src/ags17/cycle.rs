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

use super::ballistics::{Gas, GasRates, InteriorParams};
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
}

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

#[derive(Clone, Copy, Debug, Default)]
struct Rates {
    gas: GasRates,
    x: f64,
    xd: f64,
}

impl CycleParams {
    /// The force on the bolt along the barrel (rearwards positive): the gas
    /// while it acts, spring, buffer, feed, friction, and `m_b a_axis`.
    pub(super) fn bolt_force(&self, s: &CycleState, a_axis: f64) -> f64 {
        let b = &self.bolt;
        let gas = if s.gas_on {
            s.gas.p * self.round.breech_area_m2
        } else {
            0.0
        };
        let spring = b.spring_preload_n + b.spring_rate_n_per_m * s.x;
        let feed = if s.xd < 0.0 && s.x > b.feed_m.0 && s.x < b.feed_m.1 {
            // Against the (forward) return motion.
            b.feed_n
        } else {
            0.0
        };
        let friction = b.friction_n * s.xd.signum();
        gas - spring + self.buffer.force(s.x, s.xd) + feed - friction + b.mass_kg * a_axis
    }

    fn rates(&self, s: &CycleState, a_axis: f64) -> Rates {
        let gas = if s.gas_on {
            self.round.rates(&s.gas, s.x, s.xd, a_axis)
        } else {
            GasRates::default()
        };
        let xdd = if s.closed {
            0.0
        } else {
            let f = self.bolt_force(s, a_axis) / self.bolt.mass_kg;
            // At the front, the bolt cannot go further forwards.
            if s.x <= 0.0 && s.xd <= 0.0 {
                f.max(0.0)
            } else {
                f
            }
        };
        Rates {
            gas,
            x: if s.closed { 0.0 } else { s.xd },
            xd: xdd,
        }
    }

    fn advanced(&self, s: &CycleState, r: &Rates, h: f64) -> CycleState {
        CycleState {
            gas: if s.gas_on {
                self.round.advanced(&s.gas, &r.gas, h)
            } else {
                s.gas
            },
            x: s.x + h * r.x,
            xd: s.xd + h * r.xd,
            t: s.t + h,
            ..*s
        }
    }

    fn rk4(&self, s: &CycleState, h: f64, a: f64) -> CycleState {
        let k1 = self.rates(s, a);
        let k2 = self.rates(&self.advanced(s, &k1, h / 2.0), a);
        let k3 = self.rates(&self.advanced(s, &k2, h / 2.0), a);
        let k4 = self.rates(&self.advanced(s, &k3, h), a);
        let c = |f: fn(&Rates) -> f64| (f(&k1) + 2.0 * f(&k2) + 2.0 * f(&k3) + f(&k4)) / 6.0;
        let r = Rates {
            gas: GasRates {
                z: c(|r| r.gas.z),
                gas_kg: c(|r| r.gas.gas_kg),
                p: c(|r| r.gas.p),
                v: c(|r| r.gas.v),
                l: c(|r| r.gas.l),
            },
            x: c(|r| r.x),
            xd: c(|r| r.xd),
        };
        self.advanced(s, &r, h)
    }

    /// The event functions of `s`: each is negative before its event and
    /// reaches 0 at it (in the order of [`event`]'s bits after IGNITION;
    /// then the feed's two ends on the return stroke and the bolt's
    /// velocity turning, where forces jump).
    pub(super) fn guards(&self, s: &CycleState) -> [f64; 9] {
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
            if on && g.z < 1.0 { g.z - 1.0 } else { never },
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
            -s.xd,
        ]
    }

    /// Advances `s` by `h` (one sub-step) with the barrel accelerating at
    /// `a_axis`, landing on every event inside it; `fire` ignites the next
    /// round once the bolt has been closed for the firing delay. Returns
    /// the events that happened (bits of [`event`]).
    pub fn step(&self, s: &mut CycleState, h: f64, a_axis: f64, fire: bool) -> u32 {
        let mut events = 0;
        let mut left = h;
        // At most a few events in one sub-step; each costs a bisection.
        for _ in 0..16 {
            if left <= 0.0 {
                break;
            }
            if s.closed {
                // The next ignition, located: the firing delay after closing.
                let wait = if fire && !s.gas_on {
                    (self.bolt.firing_delay_s - s.closed_s).max(0.0)
                } else {
                    f64::INFINITY
                };
                if wait >= left {
                    s.closed_s += left;
                    s.t += left;
                    break;
                }
                s.closed_s += wait;
                s.t += wait;
                left -= wait;
                s.gas = self.round.ignition(self.ignition_pa);
                s.gas_on = true;
                s.closed = false;
                s.ignited_at = s.t;
                events |= event::IGNITION;
                continue;
            }
            let before = self.guards(s);
            let trial = self.rk4(s, left, a_axis);
            let after = self.guards(&trial);
            // An event happens when its guard goes from negative to ≥ 0.
            let crossed = |a: &[f64; 9], b: &[f64; 9]| (0..9).find(|&i| a[i] < 0.0 && b[i] >= 0.0);
            if crossed(&before, &after).is_none() {
                *s = trial;
                break;
            }
            // The earliest crossing: bisect the step length.
            let (mut lo, mut hi) = (0.0, left);
            for _ in 0..48 {
                let mid = 0.5 * (lo + hi);
                if crossed(&before, &self.guards(&self.rk4(s, mid, a_axis))).is_some() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let mut at = self.rk4(s, hi, a_axis);
            let which = crossed(&before, &self.guards(&at)).unwrap_or(usize::MAX);
            left -= hi;
            match which {
                0 => {
                    at.gas.moving = true;
                    events |= event::SHOT_START;
                }
                1 => {
                    at.gas.z = 1.0;
                    events |= event::BURNOUT;
                }
                2 => {
                    at.gas.exited = true;
                    at.gas.l = self.round.travel_m;
                    events |= event::MUZZLE_EXIT;
                }
                3 => {
                    at.gas_on = false;
                    events |= event::GAS_END;
                }
                4 => {
                    at.x = self.bolt.stroke_m;
                    at.xd = -self.bolt.rear_restitution * at.xd.abs();
                    events |= event::REAR_STOP;
                }
                5 => {
                    at.x = 0.0;
                    let rebound = self.bolt.front_restitution * at.xd.abs();
                    if rebound < self.bolt.closed_speed_m_s {
                        at.xd = 0.0;
                        at.closed = true;
                        at.closed_s = 0.0;
                        events |= event::CLOSED;
                    } else {
                        at.xd = rebound;
                    }
                }
                // Feed ends and the velocity's sign: only land on them.
                _ => {}
            }
            *s = at;
        }
        events
    }
}

/// Fixtures shared by the tests of the automatic's parts.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::super::ballistics::{InteriorParams, PressureForm};
    use super::super::buffer::{BufferParams, Oil};
    use super::{BoltParams, CycleParams};

    /// A cycle of the AGS-17's class (test fixtures, not the calibrated
    /// profile).
    pub(crate) fn params() -> CycleParams {
        let bore = std::f64::consts::PI * 0.015 * 0.015;
        CycleParams {
            round: InteriorParams {
                charge_kg: 0.0045,
                force_j_per_kg: 1.0e6,
                covolume_m3_per_kg: 1.0e-3,
                density_kg_per_m3: 1600.0,
                chi: 1.2,
                lambda: 1.0 / 1.2 - 1.0,
                impulse_pa_s: 60.0e3,
                gamma: 1.25,
                projectile_kg: 0.28,
                phi: 1.05,
                bore_area_m2: bore,
                breech_area_m2: bore,
                travel_m: 0.25,
                chamber_m3: 12.0e-6,
                shot_start_pa: 10.0e6,
                ambient_pa: 101_325.0,
                heat_loss_per_s: 0.0,
                form: PressureForm::EnergyBalance,
            },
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
                feed_m: (0.02, 0.07),
                feed_n: 40.0,
                firing_delay_s: 0.002,
                after_effect_end_pa: 0.2e6,
                closed_speed_m_s: 0.05,
            },
            ignition_pa: 2.0e6,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fixtures::params;
    use super::*;

    /// Runs `seconds` with the trigger held for `rounds` rounds, sub-steps
    /// of `h`: (ignition times, peak pressure and muzzle velocity per round,
    /// rear-stop strikes, the state at the end).
    fn burst(
        p: &CycleParams,
        rounds: usize,
        seconds: f64,
        h: f64,
    ) -> (Vec<f64>, Vec<(f64, f64)>, usize, CycleState) {
        let mut s = CycleState {
            closed: true,
            closed_s: 1.0,
            ..CycleState::default()
        };
        let (mut ignitions, mut shots, mut rear) = (Vec::new(), Vec::new(), 0);
        let (mut peak, mut vmuz) = (0.0f64, 0.0);
        let n = (seconds / h).round() as usize;
        for _ in 0..n {
            let fire = ignitions.len() < rounds;
            let e = p.step(&mut s, h, 0.0, fire);
            if e & event::IGNITION != 0 {
                if !ignitions.is_empty() {
                    shots.push((peak, vmuz));
                }
                ignitions.push(s.ignited_at);
                peak = 0.0;
            }
            if s.gas_on {
                peak = peak.max(s.gas.p);
            }
            if e & event::MUZZLE_EXIT != 0 {
                vmuz = s.gas.v;
            }
            if e & event::REAR_STOP != 0 {
                rear += 1;
            }
        }
        if !ignitions.is_empty() {
            shots.push((peak, vmuz));
        }
        (ignitions, shots, rear, s)
    }

    #[test]
    fn a_single_shot_cycles_the_bolt_once_and_it_closes_again() {
        let p = params();
        let (ign, shots, _, s) = burst(&p, 1, 0.5, 2e-6);
        assert_eq!(ign.len(), 1);
        let (peak, v) = shots[0];
        assert!(peak > 20e6 && v > 80.0, "{peak} Pa, {v} m/s");
        assert!(s.closed && s.x == 0.0 && !s.gas_on, "{s:?}");
    }

    #[test]
    fn with_the_trigger_held_the_rate_of_fire_comes_out_of_the_bolt() {
        let p = params();
        let (ign, shots, rear, _) = burst(&p, 4, 1.0, 2e-6);
        assert_eq!(ign.len(), 4, "{ign:?}");
        let cycles: Vec<f64> = ign.windows(2).map(|w| w[1] - w[0]).collect();
        // Every cycle alike (the bolt starts each from rest, closed).
        for c in &cycles {
            assert!((c - cycles[0]).abs() < 1e-4, "{cycles:?}");
            assert!(*c > 0.02 && *c < 0.5, "{c} s");
        }
        // And a stiffer spring returns the bolt sooner.
        let stiffer = CycleParams {
            bolt: BoltParams {
                spring_rate_n_per_m: 5000.0,
                ..p.bolt
            },
            ..p
        };
        let (ign2, _, _, _) = burst(&stiffer, 2, 1.0, 2e-6);
        assert!(
            ign2[1] - ign2[0] < cycles[0],
            "{} vs {}",
            ign2[1] - ign2[0],
            cycles[0]
        );
        assert_eq!(shots.len(), 4);
        assert_eq!(rear, 0, "this buffer stops the bolt before the rear stop");
        // Four times the flow area, a sixteenth of the buffer's force: the
        // bolt now reaches the rear stop.
        let weak = CycleParams {
            buffer: BufferParams {
                area_scale: 4.0,
                ..p.buffer
            },
            ..p
        };
        let (_, _, rear, _) = burst(&weak, 1, 0.5, 2e-6);
        assert!(
            rear >= 1,
            "a weak buffer lets the bolt strike the rear stop"
        );
    }

    #[test]
    fn without_the_trigger_the_bolt_stays_closed() {
        let p = params();
        let (ign, _, _, s) = burst(&p, 0, 0.05, 2e-6);
        assert!(ign.is_empty() && s.closed && s.x == 0.0 && !s.gas_on);
    }

    #[test]
    fn sub_steps_converge_on_pressure_velocity_and_cycle() {
        let p = params();
        let (a, sa, _, _) = burst(&p, 2, 0.6, 4e-6);
        let (b, sb, _, _) = burst(&p, 2, 0.6, 5e-7);
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert!(
            rel(sa[0].0, sb[0].0) < 0.005,
            "peak {} vs {}",
            sa[0].0,
            sb[0].0
        );
        assert!(
            rel(sa[0].1, sb[0].1) < 0.005,
            "v {} vs {}",
            sa[0].1,
            sb[0].1
        );
        assert!(
            rel(a[1] - a[0], b[1] - b[0]) < 0.005,
            "cycle {} vs {}",
            a[1] - a[0],
            b[1] - b[0]
        );
    }
}
