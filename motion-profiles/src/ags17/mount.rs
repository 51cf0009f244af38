//! The gun body on its tripod (seed 003: body 1, six DOF, on elastic-damping
//! ground; the gunner as an elastic-damping connection).
//!
//! # Derivation
//! Body 1 (gun, cradle, tripod and the gunner's share of mass the paper
//! lumps into it) is a rigid body; its coordinates `q = (u, θ)` are the
//! displacement of its centre of mass from static equilibrium (earth frame
//! `O0`: x along the barrel's horizontal direction, y to the left, z up) and
//! small rotations about `X0`, `Y0`, `Z0` (the bounce angles are at most
//! 0.07 rad: the paper's limits). With `r_j` a contact point's position
//! from the centre of mass, the point moves by `δ_j = u + θ × r_j`, and
//!
//! ```text
//! T = ½ m |u̇|² + ½ θ̇ᵀ I θ̇,
//! V = Σ_j ½ δ_jᵀ K_j δ_j,      D = Σ_j ½ δ̇_jᵀ C_j δ̇_j
//! ```
//!
//! (each foot and the gunner's shoulder a diagonal spring `K_j` and damper
//! `C_j` in the earth axes; gravity is balanced by the springs' preload at
//! equilibrium and drops out). Lagrange II gives `M q̈ + C q̇ + K q = Q` with
//! `M = diag(m, m, m, I)`, and for each contact `K += Gᵀ K_j G`, `C += Gᵀ
//! C_j G`, `G_j = [1 | −[r_j]×]` (the Jacobian of `δ_j`); a force `F` at a
//! point `r` of the body gives `Q = (F, r × F)`. Gyroscopic and centripetal
//! terms are second order in the small rates and angles and are dropped
//! (the linearisation the paper's bounce angles justify).
//!
//! A foot may be bilateral (the paper's linear springs: the ground pulls as
//! well as pushes) or unilateral: the ground's normal force on a foot is
//! its static preload plus the spring's and damper's change, never
//! negative; a lifted foot carries no force in any direction (no friction
//! without load). The preloads come from the static equilibrium of the
//! body's weight on the feet's vertical springs (solved at construction).

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};

/// How a foot touches the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// Linear springs in both directions (the paper's).
    Bilateral,
    /// The foot may lift: no tension.
    Unilateral,
}

/// A spring-damper contact at a point of the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    /// Position from the centre of mass, earth axes at equilibrium, m.
    pub at_m: [f64; 3],
    /// Stiffness along x, y, z, N/m.
    pub stiffness_n_per_m: [f64; 3],
    /// Damping along x, y, z, N·s/m.
    pub damping_n_s_per_m: [f64; 3],
}

/// The body, its three feet and the gunner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountParams {
    /// Mass m, kg.
    pub mass_kg: f64,
    /// Principal moments of inertia about x, y, z at the centre of mass, kg·m².
    pub inertia_kg_m2: [f64; 3],
    /// The tripod's feet.
    pub feet: [Joint; 3],
    /// Bilateral or unilateral feet.
    pub contact: Contact,
    /// The gunner's connection (shoulder, hands).
    pub gunner: Joint,
    /// Gravity, m/s².
    pub gravity_m_per_s2: f64,
    /// Coulomb friction coefficient of a unilateral foot on the ground: a
    /// loaded foot's horizontal force is at most this times its normal
    /// force, beyond it the foot slides (bilateral feet: the paper's linear
    /// springs, no limit).
    pub friction_coefficient: f64,
}

/// The body's state: displacement from equilibrium and small rotations,
/// and their rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MountState {
    /// (u, θ): m, rad.
    pub q: [f64; 6],
    /// (u̇, θ̇): m/s, rad/s.
    pub qd: [f64; 6],
    /// Where each foot's horizontal springs are anchored in the ground,
    /// from the foot's place at equilibrium (x, y), m: a lifted foot
    /// lands where it comes down, not where it started
    /// ([`Mount::reanchor`]).
    pub anchor_m: [[f64; 2]; 3],
}

/// A mount could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MountError {
    /// The feet's vertical springs cannot carry the weight statically.
    #[error("the tripod's feet cannot carry the body statically ({0})")]
    Static(String),
}

/// The mount, ready to integrate.
#[derive(Clone, Debug)]
pub struct Mount {
    p: MountParams,
    minv: Vector6<f64>,
    /// Static normal force on each foot, N (≥ 0).
    preload_n: [f64; 3],
    /// Stiffness matrix of the bilateral mount (for its energy).
    k: Matrix6<f64>,
    /// The preloads carry masses besides the body ([`Mount::carrying`]).
    carries: bool,
}

fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r[2], r[1], r[2], 0.0, -r[0], -r[1], r[0], 0.0)
}

/// `G = [1 | −[r]×]`: δ = u + θ × r = u − r × θ.
fn jacobian(r: &[f64; 3]) -> SMatrix<f64, 3, 6> {
    let r = Vector3::from(*r);
    let mut g = SMatrix::<f64, 3, 6>::zeros();
    g.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    g.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&r)));
    g
}

impl Mount {
    /// Builds the mount: the matrices, and the feet's static preloads
    /// (the weight shared by the feet's vertical springs, the gunner's
    /// springs unloaded at equilibrium).
    pub fn new(p: MountParams) -> Result<Self, MountError> {
        let mut k = Matrix6::zeros();
        for j in p.feet.iter().chain(std::iter::once(&p.gunner)) {
            let g = jacobian(&j.at_m);
            k += g.transpose() * Matrix3::from_diagonal(&Vector3::from(j.stiffness_n_per_m)) * g;
        }
        let preload_n = Self::preloads(&p, &[])?;
        let m = p.mass_kg;
        let [ix, iy, iz] = p.inertia_kg_m2;
        Ok(Self {
            p,
            minv: Vector6::new(1.0 / m, 1.0 / m, 1.0 / m, 1.0 / ix, 1.0 / iy, 1.0 / iz),
            preload_n,
            k,
            carries: false,
        })
    }

    /// The feet's static normal forces for the body's weight and the
    /// masses `extra` at their places (heave, roll, pitch on the feet's
    /// vertical springs, no moment about the centre of mass left).
    fn preloads(p: &MountParams, extra: &[(f64, [f64; 3])]) -> Result<[f64; 3], MountError> {
        let mut a = Matrix3::zeros();
        for f in &p.feet {
            let kz = f.stiffness_n_per_m[2];
            let (x, y) = (f.at_m[0], f.at_m[1]);
            // Displacement of foot j: w + φ y − θ x (heave w, roll φ, pitch θ).
            let g = Vector3::new(1.0, y, -x);
            a += kz * g * g.transpose();
        }
        // Gravity's generalised force (heave, roll, pitch).
        let gr = p.gravity_m_per_s2;
        let mut load = Vector3::new(-p.mass_kg * gr, 0.0, 0.0);
        for (m, r) in extra {
            load += Vector3::new(-m * gr, -m * gr * r[1], m * gr * r[0]);
        }
        let sol = a.lu().solve(&load).ok_or_else(|| {
            MountError::Static("the feet are in a line or have no vertical stiffness".into())
        })?;
        let mut preload_n = [0.0; 3];
        for (j, f) in p.feet.iter().enumerate() {
            let d = sol[0] + sol[1] * f.at_m[1] - sol[2] * f.at_m[0];
            preload_n[j] = -f.stiffness_n_per_m[2] * d;
            if preload_n[j] < 0.0 {
                return Err(MountError::Static(format!(
                    "foot {} would pull the ground ({:.1} N): the centre of mass is outside the feet",
                    j + 1,
                    preload_n[j]
                )));
            }
        }
        Ok(preload_n)
    }

    /// The mount carrying, besides the body's own weight, the masses
    /// `extra` (kg, at m from the body's centre of mass) at equilibrium:
    /// the feet's preloads solved again with their weight and moment
    /// (the gun's bolt, the chambered grenade, the box's rounds).
    pub fn carrying(mut self, extra: &[(f64, [f64; 3])]) -> Result<Self, MountError> {
        self.preload_n = Self::preloads(&self.p, extra)?;
        self.carries = !extra.is_empty();
        Ok(self)
    }

    /// Whether the preloads carry masses besides the body's.
    pub fn carries(&self) -> bool {
        self.carries
    }

    /// The static normal forces on the feet, N.
    pub fn preloads_n(&self) -> [f64; 3] {
        self.preload_n
    }

    /// The parameters.
    pub fn params(&self) -> &MountParams {
        &self.p
    }

    /// The generalised force of a force `f` (earth axes, N) at `r` (m from
    /// the centre of mass).
    pub fn generalised(f: &[f64; 3], r: &[f64; 3]) -> Vector6<f64> {
        Vector6::new(
            f[0],
            f[1],
            f[2],
            r[1] * f[2] - r[2] * f[1],
            r[2] * f[0] - r[0] * f[2],
            r[0] * f[1] - r[1] * f[0],
        )
    }

    /// The force of contact `j` on the body (earth axes, N, beyond its
    /// static preload), the foot's unilateral rule applied.
    fn joint_force(
        &self,
        j: &Joint,
        preload: Option<f64>,
        anchor: [f64; 2],
        s: &MountState,
    ) -> [f64; 3] {
        // δ = u + θ × r and its rate (`G q` written out: this is the
        // inner loop of every sub-step).
        let r = &j.at_m;
        let at = |v: &[f64; 6]| {
            [
                v[0] + v[4] * r[2] - v[5] * r[1],
                v[1] + v[5] * r[0] - v[3] * r[2],
                v[2] + v[3] * r[1] - v[4] * r[0],
            ]
        };
        let mut d = at(&s.q);
        let dd = at(&s.qd);
        d[0] -= anchor[0];
        d[1] -= anchor[1];
        let mut f = [0.0; 3];
        for i in 0..3 {
            f[i] = -j.stiffness_n_per_m[i] * d[i] - j.damping_n_s_per_m[i] * dd[i];
        }
        if let (Contact::Unilateral, Some(n0)) = (self.p.contact, preload) {
            // The ground pushes, never pulls: a lifted foot carries nothing.
            let normal = n0 + f[2];
            if normal <= 0.0 {
                return [0.0, 0.0, -n0];
            }
            // Nor does it hold more sideways than friction allows.
            let limit = self.p.friction_coefficient * normal;
            // Squares compared first: `hypot` was 17 % of a burst's model
            // time (perf, BENCHMARKS.md) and a foot rarely slides.
            let h2 = f[0] * f[0] + f[1] * f[1];
            if h2 > limit * limit {
                let h = h2.sqrt();
                f[0] *= limit / h;
                f[1] *= limit / h;
            }
        }
        f
    }

    /// The generalised force of the feet and the gunner on the body in
    /// state `s` (beyond the static preloads, which balance gravity).
    pub fn forces(&self, s: &MountState) -> Vector6<f64> {
        let mut q = Vector6::zeros();
        for (j, foot) in self.p.feet.iter().enumerate() {
            q += Self::generalised(
                &self.joint_force(foot, Some(self.preload_n[j]), s.anchor_m[j], s),
                &foot.at_m,
            );
        }
        q + Self::generalised(
            &self.joint_force(&self.p.gunner, None, [0.0; 2], s),
            &self.p.gunner.at_m,
        )
    }

    /// Unilateral feet: a foot off the ground (carrying nothing) takes its
    /// horizontal anchor along, so that it lands where it comes down —
    /// springs anchored where the foot started would release, at landing,
    /// an energy the flight never stored. Called after each sub-step.
    pub fn reanchor(&self, s: &mut MountState) {
        if self.p.contact != Contact::Unilateral {
            return;
        }
        for (j, foot) in self.p.feet.iter().enumerate() {
            let f = self.joint_force(foot, Some(self.preload_n[j]), s.anchor_m[j], s);
            let d = jacobian(&foot.at_m) * Vector6::from(s.q);
            let normal = self.preload_n[j] + f[2];
            if normal <= 0.0 {
                s.anchor_m[j] = [d[0], d[1]];
                continue;
            }
            // A foot whose springs pull harder than friction holds slides:
            // its anchor follows to where the springs pull with the limit
            // (an elasto-plastic friction contact).
            let limit = self.p.friction_coefficient * normal;
            let k = foot.stiffness_n_per_m;
            let stretch = [d[0] - s.anchor_m[j][0], d[1] - s.anchor_m[j][1]];
            let (sx, sy) = (k[0] * stretch[0], k[1] * stretch[1]);
            let spring2 = sx * sx + sy * sy;
            if spring2 > limit * limit {
                let keep = limit / spring2.sqrt();
                s.anchor_m[j] = [d[0] - stretch[0] * keep, d[1] - stretch[1] * keep];
            }
        }
    }

    /// q̈ with the extra generalised force `q_ext` (the automatic's
    /// reactions, gravity excluded: it is balanced at equilibrium).
    pub fn accelerations(&self, s: &MountState, q_ext: &Vector6<f64>) -> Vector6<f64> {
        (self.forces(s) + q_ext).component_mul(&self.minv)
    }

    /// The body's mass matrix `diag(m, m, m, I)`.
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        Matrix6::from_diagonal(&self.minv.map(|v| 1.0 / v))
    }

    /// The Jacobian of a body point's displacement, `δ = G q`.
    pub fn point_jacobian(r: &[f64; 3]) -> SMatrix<f64, 3, 6> {
        jacobian(r)
    }

    /// Damping and stiffness matrices `C`, `K` of the contacts about
    /// equilibrium (every foot loaded there, so either contact law).
    pub fn damping_stiffness(&self) -> (Matrix6<f64>, Matrix6<f64>) {
        let mut c = Matrix6::zeros();
        for j in self.p.feet.iter().chain(std::iter::once(&self.p.gunner)) {
            let g = jacobian(&j.at_m);
            c += g.transpose() * Matrix3::from_diagonal(&Vector3::from(j.damping_n_s_per_m)) * g;
        }
        (c, self.k)
    }

    /// Kinetic plus elastic energy of the bilateral mount, J.
    pub fn energy_j(&self, s: &MountState) -> f64 {
        let (q, qd) = (SVector::<f64, 6>::from(s.q), SVector::<f64, 6>::from(s.qd));
        let m = Matrix6::from_diagonal(&self.minv.map(|v| 1.0 / v));
        0.5 * (qd.transpose() * m * qd)[0] + 0.5 * (q.transpose() * self.k * q)[0]
    }
}

/// Fixtures shared by the tests of the gun's parts.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::{Contact, Joint, MountParams};

    /// A tripod of the SAG-17's class (test fixtures, not the profile):
    /// one front foot, two hind feet, the centre of mass between them.
    pub(crate) fn params(contact: Contact) -> MountParams {
        let foot = |x: f64, y: f64| Joint {
            at_m: [x, y, -0.35],
            stiffness_n_per_m: [2.0e5, 2.0e5, 4.0e5],
            damping_n_s_per_m: [800.0, 800.0, 1500.0],
        };
        MountParams {
            mass_kg: 45.0,
            inertia_kg_m2: [1.2, 3.5, 3.8],
            feet: [foot(0.55, 0.0), foot(-0.45, 0.45), foot(-0.45, -0.45)],
            contact,
            gunner: Joint {
                at_m: [-0.7, 0.0, 0.05],
                stiffness_n_per_m: [8.0e3, 4.0e3, 6.0e3],
                damping_n_s_per_m: [300.0, 200.0, 250.0],
            },
            gravity_m_per_s2: 9.80665,
            friction_coefficient: 0.6,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fixtures::params;
    use super::*;

    fn rk4(m: &Mount, s: &MountState, h: f64, f: &Vector6<f64>) -> MountState {
        let d = |s: &MountState| (Vector6::from(s.qd), m.accelerations(s, f));
        let add = |s: &MountState, k: &(Vector6<f64>, Vector6<f64>), h: f64| MountState {
            q: (Vector6::from(s.q) + k.0 * h).into(),
            qd: (Vector6::from(s.qd) + k.1 * h).into(),
            ..*s
        };
        let k1 = d(s);
        let k2 = d(&add(s, &k1, h / 2.0));
        let k3 = d(&add(s, &k2, h / 2.0));
        let k4 = d(&add(s, &k3, h));
        MountState {
            q: (Vector6::from(s.q) + (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0) * (h / 6.0)).into(),
            qd: (Vector6::from(s.qd) + (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1) * (h / 6.0)).into(),
            ..*s
        }
    }

    #[test]
    fn the_feet_carry_the_weight_and_at_rest_it_stays_at_rest() {
        let m = Mount::new(params(Contact::Bilateral)).expect("mount");
        let n = m.preloads_n();
        let w = 45.0 * 9.80665;
        assert!((n.iter().sum::<f64>() - w).abs() < 1e-9 * w, "{n:?}");
        // No moment: Σ N x = 0, Σ N y = 0.
        let feet = m.params().feet;
        let mx: f64 = (0..3).map(|j| n[j] * feet[j].at_m[0]).sum();
        assert!(mx.abs() < 1e-9 * w);
        assert!((n[1] - n[2]).abs() < 1e-9 * w, "symmetric hind feet");
        let a = m.accelerations(&MountState::default(), &Vector6::zeros());
        assert_eq!(a, Vector6::zeros());
    }

    #[test]
    fn undamped_the_bilateral_mount_conserves_energy() {
        let mut p = params(Contact::Bilateral);
        for f in &mut p.feet {
            f.damping_n_s_per_m = [0.0; 3];
        }
        p.gunner.damping_n_s_per_m = [0.0; 3];
        let m = Mount::new(p).expect("mount");
        let mut s = MountState {
            qd: [0.05, -0.02, 0.1, 0.3, -0.4, 0.2],
            ..MountState::default()
        };
        let e0 = m.energy_j(&s);
        for _ in 0..20_000 {
            s = rk4(&m, &s, 2e-5, &Vector6::zeros());
        }
        let e = m.energy_j(&s);
        assert!(((e - e0) / e0).abs() < 1e-6, "{e0} → {e}");
    }

    #[test]
    fn a_lifted_foot_carries_nothing_but_a_bilateral_one_pulls() {
        let p = params(Contact::Unilateral);
        let m = Mount::new(p).expect("mount");
        // Lift the whole body by 5 cm: every foot off the ground.
        let s = MountState {
            q: [0.0, 0.0, 0.05, 0.0, 0.0, 0.0],
            ..MountState::default()
        };
        let a = m.accelerations(&s, &Vector6::zeros());
        // Only gravity (the preloads gone) and the gunner act.
        let gunner_z = -p.gunner.stiffness_n_per_m[2] * 0.05;
        assert!(
            (a[2] - (-9.80665 + gunner_z / p.mass_kg)).abs() < 1e-9,
            "{a}"
        );
        let b = Mount::new(params(Contact::Bilateral)).expect("mount");
        let ab = b.accelerations(&s, &Vector6::zeros());
        assert!(
            ab[2] < a[2] - 100.0,
            "the bilateral feet pull it back hard: {} vs {}",
            ab[2],
            a[2]
        );
        // Pressed down, both are the same.
        let s = MountState {
            q: [0.0, 0.0, -0.001, 0.0, 0.0, 0.0],
            ..MountState::default()
        };
        assert_eq!(
            m.accelerations(&s, &Vector6::zeros()),
            b.accelerations(&s, &Vector6::zeros())
        );
    }

    #[test]
    fn a_force_along_the_barrel_above_the_centre_of_mass_pitches_the_body() {
        let m = Mount::new(params(Contact::Bilateral)).expect("mount");
        // Recoil: a rearward force 0.1 m above the centre of mass.
        let q = Mount::generalised(&[-1000.0, 0.0, 0.0], &[0.3, 0.0, 0.1]);
        let a = m.accelerations(&MountState::default(), &q);
        // +θ about y (to the left) turns x towards −z: nose down; a
        // rearward force above the centre of mass raises the muzzle.
        assert!(a[0] < 0.0 && a[4] < 0.0, "back and muzzle up: {a}");
        assert_eq!((a[1], a[3], a[5]), (0.0, 0.0, 0.0));
        // The centre of mass outside the feet is refused.
        let mut p = params(Contact::Unilateral);
        for f in &mut p.feet {
            f.at_m[0] += 2.0;
        }
        assert!(Mount::new(p).is_err());
    }
}
