//! The bolt's hydraulic buffer (seed 003, eqs. 1-3, Table 2).
//!
//! Oil driven by the piston (area `A_t`) flows through the groove (area
//! `a_x`) and the piston's hole (`a_1`). With the oil incompressible, the
//! flow steady and the losses proportional to the flow's kinetic energy
//! (the paper's assumptions), Bernoulli through the orifice gives the
//! pressure drop `Δp = k (ρ/2) (A_t v / (a_x + a_1))²` and the force
//! `F = Δp A_t = (k γ / 2g) A_t³ / (a_x + a_1)² · v²` — eqs. 2-3, with
//! `γ / g = ρ` (Table 2's specific weights in kG/dm³ are densities in
//! kg/dm³).
//!
//! The groove: constant area `a_0` over section I, then (section II)
//! closing linearly. The printed `a_x = a_0 x / λ` leaves the origin of `x`
//! open; read from the closed bolt, the groove would *open* along the
//! recoil and the buffer brake least where the bolt must be stopped. The
//! reading taken: `x` is the distance left to the groove's end, so
//! `a_x = a_0 s / λ` with `s` running from `λ` (the end of section I, where
//! `a_x = a_0`: the area is continuous) to 0 (the end of the stroke's
//! groove, where only the hole `a_1` is left and the force is largest) —
//! the behaviour the paper's Fig. 5 caption and the buffer's purpose
//! describe (braking smoothly, hardest before the rear stop).
//!
//! Both directions: the paper says the buffer slows the bolt "in both
//! directions" but prints no return law. Derived: the same orifice flow,
//! reversed, with its own drag coefficient (`assumed:` equal to the
//! recoil's unless the profile says otherwise), the force always against
//! the bolt's velocity. Viscosity does not enter eqs. 2-3, so an oil acts
//! through its specific weight only.

/// The buffer oils of Table 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Oil {
    /// Steol-M, 1.09-1.10 kG/dm³.
    SteolM,
    /// AY, 0.89-0.90 kG/dm³.
    Ay,
    /// Petroleum, 0.78-0.83 kG/dm³.
    Petroleum,
}

impl Oil {
    /// Density, kg/m³: the middle of Table 2's specific-weight range.
    pub fn density_kg_per_m3(self) -> f64 {
        match self {
            Oil::SteolM => 1095.0,
            Oil::Ay => 895.0,
            Oil::Petroleum => 805.0,
        }
    }

    /// Name as in profiles.
    pub fn name(self) -> &'static str {
        match self {
            Oil::SteolM => "steol-m",
            Oil::Ay => "ay",
            Oil::Petroleum => "petroleum",
        }
    }
}

/// The buffer's geometry and oil.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BufferParams {
    /// The oil.
    pub oil: Oil,
    /// Piston area A_t, m².
    pub piston_area_m2: f64,
    /// Groove area on section I a_0, m².
    pub groove_area_m2: f64,
    /// The piston hole's area a_1, m².
    pub hole_area_m2: f64,
    /// Length of section I from the closed bolt, m.
    pub section1_m: f64,
    /// Length of section II (the groove closing to nothing), λ, m.
    pub section2_m: f64,
    /// Drag coefficient k of the recoil flow.
    pub drag_recoil: f64,
    /// Drag coefficient of the return flow.
    pub drag_return: f64,
    /// Scale of every flow area (1: as designed; the study's ±5 %).
    pub area_scale: f64,
}

impl BufferParams {
    /// The groove's area at bolt travel `x` (m from the closed bolt), m².
    pub fn groove_area(&self, x: f64) -> f64 {
        let a0 = self.groove_area_m2 * self.area_scale;
        if x <= self.section1_m {
            return a0;
        }
        let s = (self.section1_m + self.section2_m - x).clamp(0.0, self.section2_m);
        a0 * s / self.section2_m
    }

    /// The buffer's force on the bolt at travel `x` moving at `v` (m/s,
    /// rearwards positive), N: against the velocity.
    pub fn force(&self, x: f64, v: f64) -> f64 {
        let a = self.groove_area(x) + self.hole_area_m2 * self.area_scale;
        let k = if v >= 0.0 {
            self.drag_recoil
        } else {
            self.drag_return
        };
        let at = self.piston_area_m2;
        -v.signum() * k * 0.5 * self.oil.density_kg_per_m3() * at * at * at / (a * a) * v * v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn buffer() -> BufferParams {
        BufferParams {
            oil: Oil::SteolM,
            piston_area_m2: 2.0e-4,
            groove_area_m2: 4.0e-6,
            hole_area_m2: 1.0e-6,
            section1_m: 0.03,
            section2_m: 0.05,
            drag_recoil: 1.5,
            drag_return: 1.5,
            area_scale: 1.0,
        }
    }

    #[test]
    fn the_groove_is_continuous_and_closes_towards_the_end_of_the_stroke() {
        let b = buffer();
        assert_eq!(b.groove_area(0.0), b.groove_area_m2);
        assert_eq!(b.groove_area(0.03), b.groove_area_m2);
        assert!((b.groove_area(0.030_001) - b.groove_area_m2).abs() < 1e-9);
        assert!((b.groove_area(0.055) - 0.5 * b.groove_area_m2).abs() < 1e-18);
        assert_eq!(b.groove_area(0.08), 0.0);
        assert_eq!(b.groove_area(0.2), 0.0);
        // Hardest just before the end: only the hole is left.
        let v = 3.0;
        assert!(b.force(0.079, v).abs() > b.force(0.03, v).abs());
    }

    #[test]
    fn the_force_is_bernoulli_through_the_orifice_and_opposes_the_bolt() {
        let b = buffer();
        let (x, v) = (0.01, 4.0);
        let a = b.groove_area_m2 + b.hole_area_m2;
        let dp = b.drag_recoil * 0.5 * 1095.0 * (b.piston_area_m2 * v / a).powi(2);
        assert!((b.force(x, v) + dp * b.piston_area_m2).abs() < 1e-9 * dp);
        assert!(b.force(x, -v) > 0.0 && b.force(x, v) < 0.0);
        assert_eq!(b.force(x, 0.0), 0.0);
        // v²: twice the speed, four times the force.
        assert!((b.force(x, 2.0 * v) / b.force(x, v) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn oils_differ_by_their_specific_weight_and_flow_area_by_its_square() {
        let b = buffer();
        let f = |o: Oil| BufferParams { oil: o, ..b }.force(0.01, 3.0);
        assert!((f(Oil::Ay) / f(Oil::SteolM) - 895.0 / 1095.0).abs() < 1e-12);
        assert!(f(Oil::Petroleum).abs() < f(Oil::Ay).abs());
        let wider = BufferParams {
            area_scale: 1.05,
            ..b
        };
        assert!(
            (wider.force(0.01, 3.0) / b.force(0.01, 3.0) - 1.0 / 1.05f64.powi(2)).abs() < 1e-12
        );
    }
}
