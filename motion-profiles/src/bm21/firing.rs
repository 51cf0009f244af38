//! The firing force of one BM-21 rocket on the launcher (seed 000, section
//! 2.5, eqs. 20-22), as a force along the tube, positive towards the muzzle.
//!
//! Three phases:
//! - braking (0 … t_k = 0.025 s, eq. 20): the motor's thrust rises against
//!   the detent, which holds the rocket until F_k; the launcher is pushed
//!   towards the muzzle by F_k·t/t_k. (The paper's −Q sin φ is the rocket's
//!   weight along the tube; it is static, carried by the launcher before and
//!   after — it belongs to the mass update, not to the transient: left out.)
//! - guide (t_k … t_c = 0.121 s, eq. 21): the rocket runs along the tube,
//!   the launcher feels the groove's reaction, "not large", linear from F_c1
//!   to F_c2. Eq. 21's inputs (thrust with losses, drag torque, helix angle,
//!   friction) are not given: F_c1, F_c2 are assumed.
//! - exhaust (from t_c, eq. 22): the jet of the departed rocket acts on the
//!   launcher; the paper gives no pressure law, duration or size. Assumed: a
//!   half-sine `−F_e·sin(π(t − t_c)/T_e)` over T_e, F_e and T_e calibrated to
//!   Table 2 on the full model (test `bm21_calibration`).
//!
//! Open (issue 6, NOTES.md): the least-squares calibration against Table 2
//! (F_k held in the paper's 6-8 kN: 8 kN, T_e = 0.145 s) gives a *negative*
//! F_e of 10.9 kN, i.e. an exhaust force towards the muzzle, where the text
//! describes the jet acting on the launcher's front and eq. 22 gives the
//! exhaust phase the opposite sign of the braking phase. The profile uses
//! the fitted values; the sign is not resolved.

/// The firing force's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiringForce {
    /// Detent release force F_k, N (seed 000: "about 6 kN to 8 kN").
    pub f_k_n: f64,
    /// End of the braking ramp t_k, s (seed 000: 0.025 s).
    pub t_k_s: f64,
    /// Guide-phase force at t_k, N (assumed).
    pub f_c1_n: f64,
    /// Guide-phase force at t_c, N (assumed).
    pub f_c2_n: f64,
    /// Muzzle exit t_c, s (seed 000: 0.121 s).
    pub t_c_s: f64,
    /// Exhaust-phase peak, N: the force is −F_e·sin(…), backwards for F_e > 0
    /// (assumed law, calibrated; the fit gives F_e < 0).
    pub f_e_n: f64,
    /// Exhaust-phase duration, s (assumed, calibrated).
    pub t_e_s: f64,
}

impl FiringForce {
    /// The force along the tube at `t` s after ignition, N (+ = towards the
    /// muzzle, on the launcher).
    pub fn along_tube(&self, t: f64) -> f64 {
        if t < 0.0 {
            0.0
        } else if t < self.t_k_s {
            self.f_k_n * t / self.t_k_s
        } else if t < self.t_c_s {
            let s = (t - self.t_k_s) / (self.t_c_s - self.t_k_s);
            self.f_c1_n + s * (self.f_c2_n - self.f_c1_n)
        } else if t < self.t_c_s + self.t_e_s {
            -self.f_e_n * (std::f64::consts::PI * (t - self.t_c_s) / self.t_e_s).sin()
        } else {
            0.0
        }
    }

    /// How long the force acts, s.
    pub fn duration_s(&self) -> f64 {
        self.t_c_s + self.t_e_s
    }

    /// The same force with the exhaust phase only (unit peak) or without it:
    /// the two shapes a least-squares calibration combines.
    pub fn parts(&self) -> (FiringForce, FiringForce) {
        let launch = FiringForce {
            f_e_n: 0.0,
            ..*self
        };
        let exhaust = FiringForce {
            f_k_n: 0.0,
            f_c1_n: 0.0,
            f_c2_n: 0.0,
            f_e_n: 1.0,
            ..*self
        };
        (launch, exhaust)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_phases_follow_each_other() {
        let f = FiringForce {
            f_k_n: 7000.0,
            t_k_s: 0.025,
            f_c1_n: 1000.0,
            f_c2_n: 500.0,
            t_c_s: 0.121,
            f_e_n: 5000.0,
            t_e_s: 0.2,
        };
        assert_eq!(f.along_tube(-1.0), 0.0);
        assert!((f.along_tube(0.0125) - 3500.0).abs() < 1e-9);
        assert!((f.along_tube(0.025) - 1000.0).abs() < 1e-9);
        assert!((f.along_tube(0.121 + 0.1) + 5000.0).abs() < 1e-6);
        assert_eq!(f.along_tube(0.4), 0.0);
        assert!((f.duration_s() - 0.321).abs() < 1e-12);
    }
}
