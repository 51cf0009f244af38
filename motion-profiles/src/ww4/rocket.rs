//! The 70 mm rocket on the guide (seed 004: NLPR-70; the paper prints
//! none of its data; the profile cites `../shared/notes/models.md`'s 70 mm
//! class figures or says `assumed:`).
//!
//! Motor: the thrust rises linearly over `rise_s` from ignition (a force
//! step would cost RK4 its order; the ignition transient of a solid motor
//! is milliseconds) and stays at `P₀` to burnout, with the total impulse
//! `m_prop c` (`c` the effective exhaust velocity). The mass flow is
//! `P/c`, so `m(t) = m₀ − I(t)/c`; the inertias scale with the mass
//! (`assumed:`, as the BM-21's). The motor's roll moment (canted nozzles)
//! is `M_p = κ P`, `κ` chosen so that the spin at burnout, with no roll
//! damping, is the profile's (models.md: about 20 rev/s).
//!
//! Release and exit: a detent holds the rocket until the thrust beats it
//! and the weight's share along the guide (`P − m g sin α ≥ F_d`); the
//! rocket leaves the guide when its travel from rest reaches
//! `travel_m`. A motor that burns out before it is released leaves the
//! rocket on the guide: a named event.

use std::f64::consts::TAU;

use super::launcher::Rider;

/// The rocket.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RocketParams {
    /// Mass at ignition, kg.
    pub mass_kg: f64,
    /// Propellant, kg.
    pub propellant_kg: f64,
    /// Burn time, s.
    pub burn_time_s: f64,
    /// Thrust rise from ignition, s.
    pub rise_s: f64,
    /// Effective exhaust velocity `c`, m/s.
    pub exhaust_velocity_m_s: f64,
    /// Calibre, m.
    pub diameter_m: f64,
    /// Length, m (the pitch inertia `m L²/12`).
    pub length_m: f64,
    /// Spin at burnout, rev/s.
    pub spin_at_burnout_rev_s: f64,
    /// The detent's hold, N.
    pub detent_n: f64,
    /// Travel on the guide from rest to exit, m.
    pub travel_m: f64,
}

impl RocketParams {
    /// `P₀`, N: the impulse `m_prop c` over the burn with its linear rise.
    pub fn full_thrust_n(&self) -> f64 {
        self.propellant_kg * self.exhaust_velocity_m_s / (self.burn_time_s - 0.5 * self.rise_s)
    }

    /// Thrust `t` s after ignition, N.
    pub fn thrust_n(&self, t: f64) -> f64 {
        if t <= 0.0 || t >= self.burn_time_s {
            0.0
        } else if t < self.rise_s {
            self.full_thrust_n() * t / self.rise_s
        } else {
            self.full_thrust_n()
        }
    }

    /// Impulse delivered by `t`, N·s.
    pub fn impulse_n_s(&self, t: f64) -> f64 {
        let p0 = self.full_thrust_n();
        let t = t.clamp(0.0, self.burn_time_s);
        if t < self.rise_s {
            0.5 * p0 * t * t / self.rise_s
        } else {
            p0 * (t - 0.5 * self.rise_s)
        }
    }

    /// Mass at `t`, kg.
    pub fn mass_at(&self, t: f64) -> f64 {
        self.mass_kg - self.impulse_n_s(t) / self.exhaust_velocity_m_s
    }

    /// Pitch and roll inertias at ignition, kg·m² (`assumed:` a uniform
    /// cylinder's `m L²/12`, and 0.9 of `½ m r²` for the roll: the motor
    /// case's mass sits at the wall).
    fn inertias0(&self) -> (f64, f64) {
        let r = 0.5 * self.diameter_m;
        (
            self.mass_kg * self.length_m * self.length_m / 12.0,
            0.9 * 0.5 * self.mass_kg * r * r,
        )
    }

    /// `∫₀ᵗ P / I_x dt`, 1/(m·s): the spin per metre of roll arm (Simpson
    /// on 1000 panels each side of the rise's corner, a panel boundary).
    fn spin_per_arm(&self, t: f64) -> f64 {
        let (_, ix0) = self.inertias0();
        let f = |t: f64| self.thrust_n(t) / (ix0 * self.mass_at(t) / self.mass_kg);
        let simpson = |a: f64, b: f64| {
            if b <= a {
                return 0.0;
            }
            let n = 1000;
            let h = (b - a) / n as f64;
            (0..=n)
                .map(|k| {
                    let w = if k == 0 || k == n {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * f(a + k as f64 * h)
                })
                .sum::<f64>()
                * h
                / 3.0
        };
        let t = t.min(self.burn_time_s * (1.0 - 1e-12));
        simpson(0.0, t.min(self.rise_s)) + simpson(self.rise_s, t)
    }

    /// `κ`, m: the roll moment per newton of thrust.
    pub fn roll_arm_m(&self) -> f64 {
        TAU * self.spin_at_burnout_rev_s / self.spin_per_arm(self.burn_time_s)
    }

    /// The spin `t` s after ignition (no roll damping on the guide), rad/s.
    pub fn spin_at(&self, t: f64, roll_arm_m: f64) -> f64 {
        roll_arm_m * self.spin_per_arm(t)
    }

    /// The rocket on the guide `t` s after ignition, in its tube `across_m`
    /// off the guide's line (`roll_arm_m` passed in: computed once).
    pub fn rider(&self, t: f64, across_m: f64, roll_arm_m: f64) -> Rider {
        let (it, ix) = self.inertias0();
        let k = self.mass_at(t) / self.mass_kg;
        let thrust = self.thrust_n(t);
        Rider {
            mass_kg: self.mass_at(t),
            pitch_inertia_kg_m2: it * k,
            roll_inertia_kg_m2: ix * k,
            across_m,
            thrust_n: thrust,
            roll_moment_n_m: roll_arm_m * thrust,
            held: false,
        }
    }

    /// Whether the detent lets go at `t` on a guide at elevation `alpha`.
    pub fn released(&self, t: f64, alpha_rad: f64, gravity: f64) -> bool {
        self.thrust_n(t) - self.mass_at(t) * gravity * alpha_rad.sin() >= self.detent_n
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A 70 mm rocket of the class (the tests' fixture; the profile cites
    /// its own).
    pub(crate) fn rocket() -> RocketParams {
        RocketParams {
            mass_kg: 10.0,
            propellant_kg: 3.2,
            burn_time_s: 1.1,
            rise_s: 0.01,
            exhaust_velocity_m_s: 2000.0,
            diameter_m: 0.07,
            length_m: 1.2,
            spin_at_burnout_rev_s: 20.0,
            detent_n: 1500.0,
            travel_m: 1.5,
        }
    }

    #[test]
    fn the_motor_delivers_its_impulse_and_burns_its_propellant() {
        let r = rocket();
        assert!((r.impulse_n_s(2.0) - 3.2 * 2000.0).abs() < 1e-9);
        assert!((r.mass_at(2.0) - 6.8).abs() < 1e-12);
        // The impulse is the thrust's integral.
        let n = 200_000;
        let h = 1.2 / n as f64;
        let sum: f64 = (0..n).map(|k| r.thrust_n((k as f64 + 0.5) * h) * h).sum();
        // (Midpoint sums: the burnout step costs up to P₀ h / 2.)
        assert!((sum - 6400.0).abs() < 0.05, "{sum}");
        assert_eq!(r.thrust_n(-1.0), 0.0);
        assert!((r.thrust_n(0.005) - 0.5 * r.full_thrust_n()).abs() < 1e-9);
    }

    #[test]
    fn the_roll_moment_spins_the_rocket_to_its_burnout_spin() {
        let r = rocket();
        let k = r.roll_arm_m();
        let n = 400_000;
        let h = r.burn_time_s / n as f64;
        let mut w = 0.0;
        for i in 0..n {
            let rd = r.rider((i as f64 + 0.5) * h, 0.0, k);
            w += rd.roll_moment_n_m / rd.roll_inertia_kg_m2 * h;
        }
        assert!((w / TAU - 20.0).abs() < 1e-3, "{} rev/s", w / TAU);
        assert!((r.spin_at(r.burn_time_s, k) / TAU - 20.0).abs() < 1e-9);
        assert!(r.spin_at(0.05, k) < r.spin_at(0.5, k));
    }

    #[test]
    fn the_detent_holds_until_the_thrust_beats_it_and_the_weight() {
        let r = rocket();
        let steep = 60f64.to_radians();
        let t_flat = (0..10_000)
            .map(|i| i as f64 * 1e-6)
            .find(|&t| r.released(t, 0.0, 9.81))
            .expect("released");
        let t_steep = (0..10_000)
            .map(|i| i as f64 * 1e-6)
            .find(|&t| r.released(t, steep, 9.81))
            .expect("released");
        assert!(t_steep > t_flat, "{t_flat} {t_steep}");
        let weak = RocketParams {
            exhaust_velocity_m_s: 3.0,
            ..r
        };
        assert!(!(0..1100).any(|i| weak.released(i as f64 * 1e-3, steep, 9.81)));
    }
}
