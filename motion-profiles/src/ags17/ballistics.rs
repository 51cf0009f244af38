//! Interior ballistics of the AGS-17's round (seed 003, eq. 7 and Table 1),
//! lumped-parameter (one mean pressure behind the grenade), with the bolt's
//! own motion enlarging the chamber.
//!
//! # The equations, derived
//! The propellant burns by the geometric law: relative burnt thickness `z`
//! with `ż = p / I_k` while `z < 1` (ξ2 of Table 1), burnt fraction
//! `ψ = χ z (1 + λ z)` (so `ψ̇ = χ (1 + 2λz) ż`, and `ψ(1) = 1` requires
//! `χ (1 + λ) = 1`: checked at load). The gas of mass `ω_c` fills the free
//! volume behind the grenade
//!
//! ```text
//! w = w0 − ω (1 − ψ) / δ − α ω_c + S l + S_b x
//! ```
//!
//! (chamber, less the unburnt propellant and the gas's covolume, plus the
//! grenade's travel `l` and the bolt's `x`). With the Noble–Abel equation of
//! state `p w = ω_c R T`, the gas's internal energy is `E = p w / (k − 1)`,
//! and the energy balance of the gas is
//!
//! ```text
//! Ė = f ω ψ̇ / (k − 1) − p (S v ξ3 + S_b ẋ) − Q̇ − h G,
//! ```
//!
//! released chemical energy (`f`, the powder force, is `R T_0`) less the work
//! on the grenade (`p S v`: the coefficient φ of secondary works shares it
//! between the grenade's kinetic energy and the rest) and on the bolt, the
//! heat lost to the barrel, and the enthalpy `h = k p w / ((k − 1) ω_c)` of
//! the gas leaving the muzzle after exit at the rate `G`. Hence
//!
//! ```text
//! w ṗ = f ω ψ̇ − p ω ψ̇ (1/δ − α) − k p (S v ξ3 + S_b ẋ) − α p G
//!       − (k − 1) Q̇ − k p w G / ω_c.
//! ```
//!
//! The printed eq. 7 writes `w ṗ = f ω ψ̇ − k p ẇ − K_p (1 − ξ3) G − K_t p`
//! with its own `ẇ = ω ψ̇ (1 − αδ)/δ + S v ξ3 + S ẋ ξx`: the burning
//! propellant's volume term carries `k` where the balance has 1 (the volume
//! freed by burning powder is filled by the new gas, which does no work on
//! anything), and the outflow's covolume is not in its `ẇ`. With α > 1/δ
//! (every propellant) that term is a gain, so the printed form gives a
//! higher pressure than the balance for the same charge. Both forms are
//! here ([`PressureForm`]); the energy balance is the default, and a test
//! checks that it conserves energy and that the printed form does not.
//!
//! The grenade moves once the pressure has passed the shot-start pressure
//! `p0` and keeps moving after (Table 1's ξ1 read as a latch: literally, the
//! grenade would stop in the bore whenever the pressure fell below `p0`):
//! `φ m v̇ = p S − m a_x` (`a_x`: the barrel's own acceleration along its
//! axis, which the grenade's relative motion sees), until it leaves the
//! rifled length `l_d` (ξ3). After exit the gas flows out of the muzzle:
//! `G` is isentropic nozzle flow through the bore area (choked while
//! `p_a / p` is below the critical ratio, subsonic after): `assumed:` the
//! textbook law (e.g. Anderson, *Modern Compressible Flow*, ch. 5) with a
//! discharge coefficient of 1, because the paper never defines `G` or
//! `K_p`. Heat loss: `(k − 1) Q̇ = K_t p` with `K_t = w · heat_loss_per_s`,
//! i.e. the gas loses `heat_loss_per_s` of its internal energy per second
//! (`assumed:` the paper defines no `K_t`; the profile states its value).
//!
//! The pressure that pushes the bolt back is the same mean pressure on the
//! case base `S_b` (the paper uses one `S`; Lagrange's gradient, which would
//! make the breech pressure a few per cent higher, is inside φ).

/// Which pressure equation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PressureForm {
    /// The gas's energy balance (default).
    EnergyBalance,
    /// Eq. 7 as printed (the burning volume term with `k`, no outflow covolume).
    Printed,
}

/// The round, the propellant and the bore.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InteriorParams {
    /// Propellant mass ω, kg.
    pub charge_kg: f64,
    /// Powder force f (= R T0), J/kg.
    pub force_j_per_kg: f64,
    /// Covolume α, m³/kg.
    pub covolume_m3_per_kg: f64,
    /// Propellant density δ, kg/m³.
    pub density_kg_per_m3: f64,
    /// Form function χ.
    pub chi: f64,
    /// Form function λ.
    pub lambda: f64,
    /// Total pressure impulse of burning I_k, Pa·s.
    pub impulse_pa_s: f64,
    /// Adiabatic exponent k.
    pub gamma: f64,
    /// Grenade mass m, kg.
    pub projectile_kg: f64,
    /// Coefficient of secondary works φ.
    pub phi: f64,
    /// Bore cross-section S, m².
    pub bore_area_m2: f64,
    /// Case-base area S_b the pressure pushes the bolt with, m².
    pub breech_area_m2: f64,
    /// Travel to the muzzle l_d, m.
    pub travel_m: f64,
    /// Chamber volume w0 (case, closed bolt), m³.
    pub chamber_m3: f64,
    /// Shot-start pressure p0, Pa.
    pub shot_start_pa: f64,
    /// Ambient pressure, Pa.
    pub ambient_pa: f64,
    /// Share of the gas's internal energy lost to the walls per second, 1/s.
    pub heat_loss_per_s: f64,
    /// Which pressure equation.
    pub form: PressureForm,
}

/// The gas and the grenade in the bore.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gas {
    /// Relative burnt thickness z (≤ 1).
    pub z: f64,
    /// Gas mass in the barrel ω_c, kg.
    pub gas_kg: f64,
    /// Mean pressure p, Pa.
    pub p: f64,
    /// Grenade velocity relative to the barrel v, m/s.
    pub v: f64,
    /// Grenade travel l, m.
    pub l: f64,
    /// The grenade has started (ξ1 latched).
    pub moving: bool,
    /// The grenade has left the muzzle (ξ3 = 0).
    pub exited: bool,
    /// The powder has burnt out (located: z reached 1). Until then the
    /// burning law runs on smoothly, so that an RK4 stage past z = 1 does
    /// not switch the burning off inside a step — that made the burnout,
    /// and with it the shot, depend on the step to first order.
    pub burnt: bool,
    /// The pressure has passed its peak (located: ṗ reached 0).
    pub peaked: bool,
}

/// Rates of [`Gas`]'s continuous part.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GasRates {
    /// ż, 1/s.
    pub z: f64,
    /// ω̇_c, kg/s.
    pub gas_kg: f64,
    /// ṗ, Pa/s.
    pub p: f64,
    /// v̇, m/s².
    pub v: f64,
    /// l̇, m/s.
    pub l: f64,
}

impl InteriorParams {
    /// Burnt fraction ψ at `z`.
    pub fn psi(&self, z: f64) -> f64 {
        let z = z.clamp(0.0, 1.0);
        self.chi * z * (1.0 + self.lambda * z)
    }

    /// The gas at ignition: the igniter's pressure is taken as a burnt
    /// thickness `z0` that gives `p_ign` in the closed chamber (`assumed:`
    /// the usual start of lumped models; the paper gives no initial state).
    pub fn ignition(&self, p_ign: f64) -> Gas {
        // p (w0 − ω(1−ψ)/δ − α ωψ) = f ω ψ  ⇒  ψ = p (w0 − ω/δ) / (ω (f + p (α − 1/δ)))
        let w = self.chamber_m3 - self.charge_kg / self.density_kg_per_m3;
        let psi = (p_ign * w
            / (self.charge_kg
                * (self.force_j_per_kg
                    + p_ign * (self.covolume_m3_per_kg - 1.0 / self.density_kg_per_m3))))
            .clamp(0.0, 1.0);
        // ψ = χ z (1 + λ z), solved for z.
        let z = if self.lambda.abs() < 1e-12 {
            psi / self.chi
        } else {
            let (a, b) = (self.chi * self.lambda, self.chi);
            (-b + (b * b + 4.0 * a * psi).max(0.0).sqrt()) / (2.0 * a)
        };
        let z = z.clamp(0.0, 1.0);
        let gas_kg = self.charge_kg * self.psi(z);
        let mut g = Gas {
            z,
            gas_kg,
            ..Gas::default()
        };
        g.p = self.force_j_per_kg * gas_kg / self.free_volume(&g, 0.0);
        g
    }

    /// Free volume behind the grenade w, m³, with the bolt at `x` (m,
    /// positive rearwards).
    pub fn free_volume(&self, g: &Gas, x: f64) -> f64 {
        let travel = if g.exited { self.travel_m } else { g.l };
        self.chamber_m3
            - self.charge_kg * (1.0 - self.psi(g.z)) / self.density_kg_per_m3
            - self.covolume_m3_per_kg * g.gas_kg
            + self.bore_area_m2 * travel
            + self.breech_area_m2 * x.max(0.0)
    }

    /// Gas temperature times R (= p w / ω_c), J/kg.
    fn rt(&self, g: &Gas, w: f64) -> f64 {
        if g.gas_kg > 0.0 {
            g.p * w / g.gas_kg
        } else {
            0.0
        }
    }

    /// Mass flow out of the muzzle after exit G, kg/s.
    pub fn outflow(&self, g: &Gas, w: f64) -> f64 {
        if !g.exited || g.p <= self.ambient_pa || g.gas_kg <= 0.0 {
            return 0.0;
        }
        let k = self.gamma;
        let rt = self.rt(g, w);
        let r = self.ambient_pa / g.p;
        let critical = (2.0 / (k + 1.0)).powf(k / (k - 1.0));
        let rho = g.p / rt;
        if r <= critical {
            // Choked: ρ0 √(k R T0) (2/(k+1))^((k+1)/(2(k−1))).
            self.bore_area_m2
                * rho
                * (k * rt).sqrt()
                * (2.0 / (k + 1.0)).powf((k + 1.0) / (2.0 * (k - 1.0)))
        } else {
            self.bore_area_m2
                * rho
                * (2.0 * k / (k - 1.0) * rt * (r.powf(2.0 / k) - r.powf((k + 1.0) / k))).sqrt()
        }
    }

    /// The rates of `g` with the bolt at `x` moving at `xd` (m, m/s,
    /// rearwards positive), the barrel accelerating at `a_axis` along its
    /// axis (m/s², forwards positive).
    pub fn rates(&self, g: &Gas, x: f64, xd: f64, a_axis: f64) -> GasRates {
        let w = self.free_volume(g, x);
        let zd = if !g.burnt {
            g.p / self.impulse_pa_s
        } else {
            0.0
        };
        let psid = self.chi * (1.0 + 2.0 * self.lambda * g.z.max(0.0)) * zd;
        let burn = self.charge_kg * psid;
        let out = self.outflow(g, w);
        let gas_kg = burn - out;
        let in_bore = g.moving && !g.exited;
        let v = if in_bore { g.v } else { 0.0 };
        // The bolt only enlarges the chamber (closed, x = 0, it is at its seat).
        let xd = if x > 0.0 || xd > 0.0 { xd } else { 0.0 };
        let swept = self.bore_area_m2 * v + self.breech_area_m2 * xd;
        let k = self.gamma;
        let vol_burn = burn * (1.0 / self.density_kg_per_m3 - self.covolume_m3_per_kg);
        let heat = self.heat_loss_per_s * w * g.p;
        let num = match self.form {
            PressureForm::EnergyBalance => {
                self.force_j_per_kg * burn
                    - g.p * vol_burn
                    - k * g.p * swept
                    - self.covolume_m3_per_kg * g.p * out
                    - heat
                    - k * self.rt(g, w) * out
            }
            PressureForm::Printed => {
                self.force_j_per_kg * burn
                    - k * g.p * (vol_burn + swept)
                    - heat
                    - k * self.rt(g, w) * out
            }
        };
        let vd = if in_bore {
            g.p * self.bore_area_m2 / (self.phi * self.projectile_kg) - a_axis / self.phi
        } else {
            0.0
        };
        GasRates {
            z: zd,
            gas_kg,
            p: num / w,
            v: vd,
            l: v,
        }
    }

    /// `g` advanced by `h` times `r`, the discrete parts kept.
    pub fn advanced(&self, g: &Gas, r: &GasRates, h: f64) -> Gas {
        Gas {
            z: g.z + h * r.z,
            gas_kg: (g.gas_kg + h * r.gas_kg).max(0.0),
            p: (g.p + h * r.p).max(0.0),
            v: g.v + h * r.v,
            l: g.l + h * r.l,
            ..*g
        }
    }

    /// The energy the burnt propellant has released so far, J
    /// (`f ω ψ / (k − 1)`).
    pub fn released_j(&self, g: &Gas) -> f64 {
        self.force_j_per_kg * self.charge_kg * self.psi(g.z) / (self.gamma - 1.0)
    }

    /// The gas's internal energy `p w / (k − 1)`, J.
    pub fn internal_j(&self, g: &Gas, x: f64) -> f64 {
        g.p * self.free_volume(g, x) / (self.gamma - 1.0)
    }
}

/// Fixtures shared by the tests of the automatic's parts.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::{InteriorParams, PressureForm};

    /// A round of the AGS-17's class (the values are test fixtures, not
    /// the calibrated profile: a 0.28 kg grenade, 30 mm bore, a few grams
    /// of fast powder).
    pub(crate) fn round() -> InteriorParams {
        InteriorParams {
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
            bore_area_m2: std::f64::consts::PI * 0.015 * 0.015,
            breech_area_m2: std::f64::consts::PI * 0.015 * 0.015,
            travel_m: 0.25,
            chamber_m3: 12.0e-6,
            shot_start_pa: 10.0e6,
            ambient_pa: 101_325.0,
            heat_loss_per_s: 0.0,
            form: PressureForm::EnergyBalance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fixtures::round;
    use super::*;

    /// One RK4 step of the gas with the bolt held at `x` (moving at `xd`).
    fn rk4(p: &InteriorParams, g: &Gas, h: f64, x: f64, xd: f64) -> Gas {
        let k1 = p.rates(g, x, xd, 0.0);
        let k2 = p.rates(&p.advanced(g, &k1, h / 2.0), x + xd * h / 2.0, xd, 0.0);
        let k3 = p.rates(&p.advanced(g, &k2, h / 2.0), x + xd * h / 2.0, xd, 0.0);
        let k4 = p.rates(&p.advanced(g, &k3, h), x + xd * h, xd, 0.0);
        let r = GasRates {
            z: (k1.z + 2.0 * k2.z + 2.0 * k3.z + k4.z) / 6.0,
            gas_kg: (k1.gas_kg + 2.0 * k2.gas_kg + 2.0 * k3.gas_kg + k4.gas_kg) / 6.0,
            p: (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p) / 6.0,
            v: (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v) / 6.0,
            l: (k1.l + 2.0 * k2.l + 2.0 * k3.l + k4.l) / 6.0,
        };
        let mut n = p.advanced(g, &r, h);
        n.moving |= n.p > p.shot_start_pa;
        if n.z >= 1.0 && !n.burnt {
            // The secant below lands on the burnout: it ends there.
            n.z = 1.0;
            n.burnt = true;
        }
        n
    }

    /// The shot with a fixed breech until the grenade leaves (or `t_end`):
    /// (state at exit or end, peak pressure, the largest relative energy
    /// error seen, time).
    fn shot(p: &InteriorParams, h: f64, t_end: f64) -> (Gas, f64, f64, f64) {
        let mut g = p.ignition(2.0e6);
        let (mut peak, mut err, mut t) = (g.p, 0.0f64, 0.0);
        let e0 = p.internal_j(&g, 0.0) - p.released_j(&g);
        while t < t_end && !g.exited {
            // Land a step on the burnout (ż jumps to 0 there): secant on
            // the step length until z ends within 1e-13 of 1.
            let mut step = h;
            if g.z < 1.0 && rk4(p, &g, h, 0.0, 0.0).z >= 1.0 {
                let (mut lo, mut hi) = (0.0, h);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if rk4(p, &g, mid, 0.0, 0.0).z >= 1.0 {
                        hi = mid
                    } else {
                        lo = mid
                    }
                }
                step = hi;
            }
            g = rk4(p, &g, step, 0.0, 0.0);
            t += step;
            peak = peak.max(g.p);
            let work = 0.5 * p.phi * p.projectile_kg * g.v * g.v;
            let balance = p.released_j(&g) - p.internal_j(&g, 0.0) - work + e0;
            err = err.max(balance.abs() / p.released_j(&g));
            if g.l >= p.travel_m {
                g.exited = true;
            }
        }
        (g, peak, err, t)
    }

    #[test]
    fn ignition_is_a_closed_chamber_state_at_the_igniter_pressure() {
        let p = round();
        let g = p.ignition(2.0e6);
        assert!((g.p - 2.0e6).abs() < 1.0, "{}", g.p);
        assert!(g.z > 0.0 && g.z < 0.05);
        assert!((p.psi(1.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_energy_balance_form_conserves_energy_and_the_printed_form_does_not() {
        let p = round();
        let (g, peak, err, t) = shot(&p, 1e-7, 0.02);
        assert!(g.exited, "the grenade leaves the bore ({t} s, l {} m)", g.l);
        assert!(err < 1e-6, "energy error {err}");
        // Low-pressure gun of this class: tens of MPa to ~ 100 MPa, ~100-200 m/s.
        assert!(peak > 20e6 && peak < 400e6, "{peak}");
        assert!(g.v > 80.0 && g.v < 300.0, "{}", g.v);
        let printed = InteriorParams {
            form: PressureForm::Printed,
            ..p
        };
        let (gp, peak_p, err_p, _) = shot(&printed, 1e-7, 0.02);
        // The printed form counts the burning volume term k times instead
        // of once: with the covolume larger than the powder's own volume
        // per kg (α > 1/δ, as for every propellant), that term is a gain,
        // so its pressure and velocity come out higher, and its books do
        // not balance.
        assert!(p.covolume_m3_per_kg > 1.0 / p.density_kg_per_m3);
        assert!(
            peak_p > peak && gp.v > g.v,
            "{peak_p} vs {peak}, {} vs {}",
            gp.v,
            g.v
        );
        assert!(err_p > 1e-3, "printed form's energy error {err_p}");
    }

    #[test]
    fn a_moving_bolt_enlarges_the_chamber_and_lowers_the_pressure() {
        let p = round();
        let g = p.ignition(2.0e6);
        let fixed = p.rates(&g, 0.0, 0.0, 0.0);
        let moving = p.rates(&g, 0.0, 5.0, 0.0);
        assert!(moving.p < fixed.p);
        // The bolt at its seat moving forwards does not shrink the chamber.
        assert_eq!(p.rates(&g, 0.0, -5.0, 0.0), fixed);
        assert!(p.free_volume(&g, 0.01) > p.free_volume(&g, 0.0));
    }

    #[test]
    fn once_started_the_grenade_keeps_moving_below_the_shot_start_pressure() {
        let p = round();
        let mut g = p.ignition(2.0e6);
        g.p = 0.5 * p.shot_start_pa;
        g.moving = true;
        g.v = 10.0;
        let r = p.rates(&g, 0.0, 0.0, 0.0);
        assert!(r.v > 0.0 && r.l == 10.0, "{r:?}");
        g.moving = false;
        let r = p.rates(&g, 0.0, 0.0, 0.0);
        assert_eq!((r.v, r.l), (0.0, 0.0));
    }

    #[test]
    fn after_exit_the_gas_flows_out_until_the_barrel_is_at_ambient() {
        let p = round();
        let (mut g, _, _, _) = shot(&p, 1e-7, 0.02);
        assert!(g.exited);
        let w = p.free_volume(&g, 0.0);
        assert!(p.outflow(&g, w) > 0.0);
        let (p0, m0) = (g.p, g.gas_kg);
        let mut last = g.p;
        for _ in 0..200_000 {
            g = rk4(&p, &g, 1e-7, 0.0, 0.0);
            assert!(g.p <= last * (1.0 + 1e-12), "pressure falls monotonically");
            last = g.p;
        }
        assert!(
            g.p < 0.05 * p0 && g.gas_kg < 0.2 * m0,
            "{} Pa, {} kg",
            g.p,
            g.gas_kg
        );
        assert!(g.p > 0.9 * p.ambient_pa);
        g.p = p.ambient_pa;
        assert_eq!(p.outflow(&g, w), 0.0);
    }
}
