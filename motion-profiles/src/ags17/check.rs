//! What no physics allows, refused before a gun is built: each part's
//! values checked, a failure naming the field, its value and why. The
//! profile (to come) maps the fields to its keys and file.

use super::ballistics::InteriorParams;
use super::buffer::BufferParams;
use super::cycle::BoltParams;

/// A value a part cannot have.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{field}` = {value}: {why}")]
pub struct Refused {
    /// The part's field.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What is allowed, or what it would break.
    pub why: String,
}

fn refuse(field: &'static str, value: f64, why: impl Into<String>) -> Result<(), Refused> {
    Err(Refused {
        field,
        value,
        why: why.into(),
    })
}

fn positive(field: &'static str, v: f64) -> Result<(), Refused> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        refuse(field, v, "must be a finite number greater than 0")
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), Refused> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        refuse(field, v, "must be a finite number, not negative")
    }
}

impl InteriorParams {
    /// Refuses a round that cannot be: negative or zero masses, areas and
    /// volumes, an inconsistent form function, a charge whose powder or
    /// whose burnt gas's covolume does not fit the chamber.
    pub fn check(&self) -> Result<(), Refused> {
        for (f, v) in [
            ("charge_kg", self.charge_kg),
            ("force_j_per_kg", self.force_j_per_kg),
            ("density_kg_per_m3", self.density_kg_per_m3),
            ("chi", self.chi),
            ("impulse_pa_s", self.impulse_pa_s),
            ("projectile_kg", self.projectile_kg),
            ("bore_area_m2", self.bore_area_m2),
            ("breech_area_m2", self.breech_area_m2),
            ("travel_m", self.travel_m),
            ("chamber_m3", self.chamber_m3),
            ("shot_start_pa", self.shot_start_pa),
        ] {
            positive(f, v)?;
        }
        for (f, v) in [
            ("covolume_m3_per_kg", self.covolume_m3_per_kg),
            ("ambient_pa", self.ambient_pa),
            ("heat_loss_per_s", self.heat_loss_per_s),
        ] {
            non_negative(f, v)?;
        }
        if self.gamma.is_nan() || self.gamma <= 1.0 || self.gamma >= 5.0 / 3.0 {
            return refuse(
                "gamma",
                self.gamma,
                "a gas's adiabatic exponent lies in (1, 5/3)",
            );
        }
        if self.phi.is_nan() || self.phi < 1.0 || self.phi >= 3.0 {
            return refuse(
                "phi",
                self.phi,
                "the coefficient of secondary works lies in [1, 3): it adds to the grenade's own mass",
            );
        }
        let psi1 = self.chi * (1.0 + self.lambda);
        if (psi1 - 1.0).abs().is_nan() || (psi1 - 1.0).abs() >= 1e-6 {
            return refuse(
                "lambda",
                self.lambda,
                format!("χ (1 + λ) must be 1 (the whole charge burnt at z = 1), is {psi1}"),
            );
        }
        let powder = self.charge_kg / self.density_kg_per_m3;
        if powder >= self.chamber_m3 {
            return refuse(
                "charge_kg",
                self.charge_kg,
                format!(
                    "the powder's own volume ({powder:.3e} m³) does not fit the chamber ({:.3e} m³)",
                    self.chamber_m3
                ),
            );
        }
        let covolume = self.covolume_m3_per_kg * self.charge_kg;
        if covolume >= self.chamber_m3 {
            return refuse(
                "charge_kg",
                self.charge_kg,
                format!(
                    "the burnt charge's covolume ({covolume:.3e} m³) does not fit the chamber ({:.3e} m³)",
                    self.chamber_m3
                ),
            );
        }
        if self.shot_start_pa <= self.ambient_pa {
            return refuse(
                "shot_start_pa",
                self.shot_start_pa,
                "must exceed the ambient pressure",
            );
        }
        Ok(())
    }
}

impl BufferParams {
    /// Refuses a buffer that cannot work: no piston, no flow area (the
    /// bolt would be locked, or stopped by an infinite force at the
    /// groove's end).
    pub fn check(&self) -> Result<(), Refused> {
        for (f, v) in [
            ("piston_area_m2", self.piston_area_m2),
            ("section2_m", self.section2_m),
            ("drag_recoil", self.drag_recoil),
            ("drag_return", self.drag_return),
            ("area_scale", self.area_scale),
        ] {
            positive(f, v)?;
        }
        non_negative("groove_area_m2", self.groove_area_m2)?;
        non_negative("section1_m", self.section1_m)?;
        if !(self.hole_area_m2.is_finite() && self.hole_area_m2 > 0.0) {
            return refuse(
                "hole_area_m2",
                self.hole_area_m2,
                "the piston's hole is the only flow area left at the groove's end: zero would stop the bolt with an infinite force",
            );
        }
        Ok(())
    }
}

impl BoltParams {
    /// Refuses a bolt that cannot cycle: no mass or stroke, a spring that
    /// cannot close it, restitutions outside [0, 1], a feed segment or a
    /// breech opening outside the stroke.
    pub fn check(&self) -> Result<(), Refused> {
        for (f, v) in [
            ("mass_kg", self.mass_kg),
            ("stroke_m", self.stroke_m),
            ("after_effect_end_pa", self.after_effect_end_pa),
            ("closed_speed_m_s", self.closed_speed_m_s),
            ("breech_open_m", self.breech_open_m),
        ] {
            positive(f, v)?;
        }
        for (f, v) in [
            ("spring_rate_n_per_m", self.spring_rate_n_per_m),
            ("friction_n", self.friction_n),
            ("feed_n", self.feed_n),
            ("firing_delay_s", self.firing_delay_s),
        ] {
            non_negative(f, v)?;
        }
        if !(self.spring_preload_n.is_finite() && self.spring_preload_n > self.friction_n) {
            return refuse(
                "spring_preload_n",
                self.spring_preload_n,
                format!(
                    "the return spring must close the bolt against its friction ({} N)",
                    self.friction_n
                ),
            );
        }
        for (f, e) in [
            ("rear_restitution", self.rear_restitution),
            ("front_restitution", self.front_restitution),
        ] {
            if !(0.0..=1.0).contains(&e) {
                return refuse(f, e, "a restitution coefficient lies in [0, 1]");
            }
        }
        let (a, b) = self.feed_m;
        if !(0.0 <= a && a < b && b <= self.stroke_m) {
            return refuse(
                "feed_m",
                b,
                format!(
                    "the feed segment ({a} to {b} m) must lie inside the stroke (0 to {} m)",
                    self.stroke_m
                ),
            );
        }
        if self.breech_open_m > self.stroke_m {
            return refuse(
                "breech_open_m",
                self.breech_open_m,
                format!("beyond the stroke ({} m)", self.stroke_m),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::ballistics::fixtures::round;
    use super::super::cycle::fixtures::params;

    #[test]
    fn the_fixtures_pass() {
        let p = params();
        assert_eq!(round().check(), Ok(()));
        assert_eq!(p.buffer.check(), Ok(()));
        assert_eq!(p.bolt.check(), Ok(()));
    }

    #[test]
    fn what_no_physics_allows_is_refused_naming_the_field() {
        let mut r = round();
        r.projectile_kg = -0.28;
        assert_eq!(r.check().expect_err("negative mass").field, "projectile_kg");
        let mut r = round();
        r.charge_kg = 0.05; // 31 cm³ of powder in a 12 cm³ chamber
        let e = r.check().expect_err("charge larger than the chamber");
        assert!(
            e.field == "charge_kg" && e.why.contains("does not fit the chamber"),
            "{e}"
        );
        let mut r = round();
        r.lambda = 0.0;
        assert_eq!(r.check().expect_err("form function").field, "lambda");
        let mut r = round();
        r.gamma = 1.0;
        assert_eq!(r.check().expect_err("gamma").field, "gamma");
        let p = params();
        let mut b = p.buffer;
        b.hole_area_m2 = 0.0;
        let e = b.check().expect_err("zero flow area");
        assert!(e.to_string().contains("infinite force"), "{e}");
        let mut b = p.buffer;
        b.area_scale = 0.0;
        assert_eq!(b.check().expect_err("area scale").field, "area_scale");
        let mut bolt = p.bolt;
        bolt.rear_restitution = 1.5;
        assert_eq!(
            bolt.check().expect_err("restitution").field,
            "rear_restitution"
        );
        let mut bolt = p.bolt;
        bolt.spring_preload_n = 0.0;
        assert_eq!(bolt.check().expect_err("spring").field, "spring_preload_n");
        let mut bolt = p.bolt;
        bolt.feed_m = (0.05, 0.2);
        assert_eq!(bolt.check().expect_err("feed").field, "feed_m");
        let mut r = round();
        r.chamber_m3 = f64::NAN;
        assert_eq!(r.check().expect_err("NaN").field, "chamber_m3");
    }
}
