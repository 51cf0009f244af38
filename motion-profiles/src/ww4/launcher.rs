//! The WW-4 launcher in the vertical plane (seed 004, sec. 3): platform,
//! guide and the rocket on it, from one kinetic energy, one potential and
//! one dissipation function (the printed equations are not used: see
//! NOTES.md, issue 15, for their slips).
//!
//! # Frames and coordinates
//! Earth frame: `X` forward (horizontal, the guide's laid direction), `Y`
//! up, origin at the platform's centre of mass `S_w` at static equilibrium.
//! The platform moves vertically and pitches only (the paper's two platform
//! coordinates): its centre of mass is at `(0, y)`, its pitch `a` is
//! positive nose-up (counter-clockwise seen from the right). The guide
//! turns about a pivot `O_v` fixed in the platform at `o = (o_x, o_y)` from
//! `S_w` (the paper's `h_v` is `o_y`, `o_x = 0`); its angle relative to the
//! platform is `b` (the elevation drive's compliance; decided: relative,
//! so that the joint's spring acts on `b` alone and the guide's inertia
//! couples into the platform's row through the absolute rate
//! `α̇ = ȧ + ḃ`), its absolute elevation `α = ε + a + b` with `ε` the laid
//! elevation. The rocket's centre of mass is at `ξ` along the guide from
//! the pivot and `η` across it (its tube's place in the pack); `φ` is its
//! roll. `q = (y, a, b, ξ, φ)`, all zero at static equilibrium but `ξ`
//! (the rocket's place at rest is `ξ₀`).
//!
//! With `R(a)` the rotation by `a`, `r_O = R(a) o`, `e = (cos α, sin α)`
//! and `n = (−sin α, cos α)`:
//!
//! ```text
//! O = (0, y) + r_O
//! G = O + d_x e + d_y n                  guide and loaded rockets, rigid
//! P = O + ξ e + η n                      the moving rocket
//! T = ½ m_w ẏ² + ½ I_w ȧ² + ½ m_g |Ġ|² + ½ I_g α̇² + ½ m_p |Ṗ|²
//!     + ½ I_pz α̇² + ½ I_px φ̇²
//! V = g (m_w y + m_g G_Y + m_p P_Y) + Σ_i (F_i0 δ_i + ½ k_i δ_i²)
//!     + τ_0 b + ½ k_31 b²
//! D = Σ_i ½ c_i δ̇_i² + ½ c_31 ḃ²
//! δ_i = y + x_i sin a − s_i               mount i at x_i on the platform
//! ```
//!
//! `s_i` is the mount's lower end (the carrier's displacement there plus
//! the servo's stroke, [`super::isolation`]); the preloads `F_i0`, `τ_0`
//! put the loaded launcher's static equilibrium at `q = 0` (solved at
//! construction), which is what the paper's static displacements do. Every
//! point's velocity is `J(q) q̇`, so Lagrange II is
//! `M(q) q̈ + h(q, q̇) = Q` with `M = Σ m JᵀJ + Σ I J_ωᵀJ_ω` and
//! `h = Σ m Jᵀ c`, `c = J̇ q̇` the point's acceleration at `q̈ = 0`:
//!
//! ```text
//! c_O = −ȧ² r_O
//! c_G = c_O − α̇² (d_x e + d_y n)
//! c_P = c_O − α̇² (ξ e + η n) + 2 ξ̇ α̇ n       (Coriolis: the factor 2)
//! ```
//!
//! (test: `h` equals the Christoffel form of a numerically differentiated
//! `M`). The rocket's mass, inertias and thrust vary in time; the
//! equations are those of the frozen mass (Meshchersky): the burnt gas
//! leaves with the rocket's velocity plus the exhaust's, whose momentum
//! flux is the thrust, so no `ṁ q̇` terms appear.
//!
//! The thrust `P_t` acts along `e`. Two readings of the paper
//! ([`ThrustReaction`]): on the rocket alone, an external force at `P`
//! (`Q = P_t Jᵀ_P e`: the launcher feels only the guide's normal
//! reactions and the thrust's moment about the pivot when the tube is off
//! its line, `−η P_t`); or, as the printed equations have it (thrust in the
//! rocket's row only while its acceleration couples into the platform's),
//! a force between the rocket and the guide along the guide, so the
//! launcher takes its reaction (`Q_ξ = P_t`, nothing else).

use nalgebra::{SMatrix, SVector};

/// Coordinates.
pub const N: usize = 5;
/// Platform heave `y`, m.
pub const Y: usize = 0;
/// Platform pitch `a`, rad.
pub const A: usize = 1;
/// Guide angle relative to the platform `b`, rad.
pub const B: usize = 2;
/// The rocket's travel `ξ` from the pivot, m.
pub const XI: usize = 3;
/// The rocket's roll `φ`, rad.
pub const PHI: usize = 4;

/// 5×5 matrix.
pub type Mat5 = SMatrix<f64, N, N>;
/// 5-vector.
pub type Vec5 = SVector<f64, N>;

/// How the motor's thrust reaches the launcher.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ThrustReaction {
    /// On the rocket alone (the exhaust leaves freely behind it): the
    /// launcher feels the guide's normal reactions only.
    Rocket,
    /// Between the rocket and the guide, as the printed equations have it:
    /// the launcher takes the thrust's reaction.
    Guide,
}

/// One Voigt-Kelvin mount between the carrier and the platform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountParams {
    /// Its place on the platform from `S_w`, along `X`, m (front positive).
    pub x_m: f64,
    /// Stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping, N·s/m.
    pub damping_n_s_per_m: f64,
}

/// The mounts' end stops: beyond `travel_m` either way from static an
/// element's deflection meets a stop, a stiff spring and damper that only
/// pushes back (it never pulls the platform onto it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountStops {
    /// The elements' travel either way from static, m.
    pub travel_m: f64,
    /// The stop's stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// The stop's damping, N·s/m.
    pub damping_n_s_per_m: f64,
}

impl MountStops {
    /// No stops (the tests of the launcher's equations).
    pub const NONE: Self = Self {
        travel_m: f64::INFINITY,
        stiffness_n_per_m: 0.0,
        damping_n_s_per_m: 0.0,
    };

    /// The stop's force against a deflection `d` at rate `dd`, N (its
    /// sign opposes `d`; 0 inside the travel).
    #[inline]
    pub fn force_n(&self, d: f64, dd: f64, damped: bool) -> f64 {
        let pen = d.abs() - self.travel_m;
        if pen <= 0.0 {
            return 0.0;
        }
        let s = d.signum();
        let c = if damped { self.damping_n_s_per_m } else { 0.0 };
        -s * (self.stiffness_n_per_m * pen + c * s * dd).max(0.0)
    }

    /// The stop's stored energy at deflection `d`, J.
    pub fn energy_j(&self, d: f64) -> f64 {
        let pen = (d.abs() - self.travel_m).max(0.0);
        0.5 * self.stiffness_n_per_m * pen * pen
    }
}

/// The launcher: platform, mounts, guide and its joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LauncherParams {
    /// Platform mass `m_w`, kg.
    pub platform_kg: f64,
    /// Platform pitch inertia about `S_w`, `I_w`, kg·m².
    pub platform_inertia_kg_m2: f64,
    /// The two mounts (front, rear).
    pub mounts: [MountParams; 2],
    /// Their end stops (both alike).
    pub stops: MountStops,
    /// The guide's pivot from `S_w` in the platform's frame, m.
    pub pivot_m: [f64; 2],
    /// Guide mass (empty tubes), kg.
    pub guide_kg: f64,
    /// Guide pitch inertia about its centre of mass, kg·m².
    pub guide_inertia_kg_m2: f64,
    /// The guide's centre of mass from the pivot, along and across it, m.
    pub guide_cg_m: [f64; 2],
    /// The elevation joint's stiffness `k_31`, N·m/rad.
    pub joint_stiffness_n_m_per_rad: f64,
    /// The elevation joint's damping `c_31`, N·m·s/rad.
    pub joint_damping_n_m_s_per_rad: f64,
    /// Laid elevation `ε`, rad.
    pub elevation_rad: f64,
    /// Gravity, m/s².
    pub gravity_m_per_s2: f64,
    /// How the thrust reaches the launcher.
    pub thrust: ThrustReaction,
}

/// A rigid body carried by the guide (the guide itself with the rockets
/// still in the pack), as seen from the pivot in the guide's frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GuideBody {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass from the pivot, along and across the guide, m.
    pub cg_m: [f64; 2],
    /// Pitch inertia about its centre of mass, kg·m².
    pub inertia_kg_m2: f64,
}

impl GuideBody {
    /// The body with a point-like mass `m` (pitch inertia `i` about its own
    /// centre) added at `at` (along, across).
    pub fn with(self, m: f64, at: [f64; 2], i: f64) -> Self {
        let total = self.mass_kg + m;
        if total <= 0.0 {
            return Self::default();
        }
        let cg = [
            (self.mass_kg * self.cg_m[0] + m * at[0]) / total,
            (self.mass_kg * self.cg_m[1] + m * at[1]) / total,
        ];
        let d2 = |p: [f64; 2]| (p[0] - cg[0]).powi(2) + (p[1] - cg[1]).powi(2);
        Self {
            mass_kg: total,
            cg_m: cg,
            inertia_kg_m2: self.inertia_kg_m2 + self.mass_kg * d2(self.cg_m) + i + m * d2(at),
        }
    }
}

/// The rocket moving on the guide at an instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rider {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Pitch (transverse) inertia about its centre of mass, kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// Roll (axial) inertia, kg·m².
    pub roll_inertia_kg_m2: f64,
    /// Its tube's offset across the guide from the pivot, m.
    pub across_m: f64,
    /// Thrust along the guide, N.
    pub thrust_n: f64,
    /// The motor's roll moment `M_p`, N·m.
    pub roll_moment_n_m: f64,
    /// Held by its detent: rigid with the guide at its `ξ` (its thrust
    /// still acts, through the detent), `ξ` not free (its roll is).
    pub held: bool,
}

/// The mounts' lower ends (carrier plus stroke) and their rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Base {
    /// Displacement of each lower end from static, m (front, rear).
    pub s_m: [f64; 2],
    /// Their rates, m/s.
    pub rate_m_s: [f64; 2],
}

/// The launcher's equations, preloads solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Launcher {
    p: LauncherParams,
    /// The mounts' static forces `F_i0` (compressive negative), N.
    preload_n: [f64; 2],
    /// The joint's static moment `τ_0`, N·m.
    preload_n_m: f64,
    /// Dampers on (off for the energy test).
    damped: bool,
}

type Col = [[f64; 2]; N];

fn dot(u: [f64; 2], v: [f64; 2]) -> f64 {
    u[0] * v[0] + u[1] * v[1]
}

fn perp(u: [f64; 2]) -> [f64; 2] {
    [-u[1], u[0]]
}

fn add(u: [f64; 2], v: [f64; 2], k: f64) -> [f64; 2] {
    [u[0] + k * v[0], u[1] + k * v[1]]
}

/// Geometry at a configuration: `r_O`, `e`, `n`, the platform pitch's
/// sine and cosine, and the guide's and the rider's Jacobians (computed
/// once per evaluation: the sines and cosines were a quarter of the
/// model's time, BENCHMARKS.md).
struct Frame {
    r_o: [f64; 2],
    e: [f64; 2],
    n: [f64; 2],
    sa: f64,
    ca: f64,
    jg: Col,
    jp: Col,
    /// The rider's place (along, across).
    at_p: [f64; 2],
}

impl Launcher {
    /// The launcher with its preloads for static equilibrium at `q = 0`
    /// with `guide` on it and `rider` (if any) at `xi0_m`; `Err` names
    /// what cannot stand (the mounts at one place).
    pub fn new(
        p: LauncherParams,
        guide: &GuideBody,
        rider: Option<(&Rider, f64)>,
    ) -> Result<Self, String> {
        let [x1, x2] = [p.mounts[0].x_m, p.mounts[1].x_m];
        if (x1 - x2).abs() < 1e-6 {
            return Err(format!(
                "the mounts are both at {x1} m: the platform's pitch has no support"
            ));
        }
        let mut l = Self {
            p,
            preload_n: [0.0; 2],
            preload_n_m: 0.0,
            damped: true,
        };
        let mut q = Vec5::zeros();
        if let Some((_, xi0)) = rider {
            q[XI] = xi0;
        }
        let r = rider.map(|(r, _)| Rider {
            thrust_n: 0.0,
            roll_moment_n_m: 0.0,
            ..*r
        });
        let g = l.gravity(&q, guide, r.as_ref());
        // Q_y: g_y − F1 − F2 = 0; Q_a: g_a − x1 F1 − x2 F2 = 0; Q_b: g_b − τ0 = 0.
        let det = x2 - x1;
        l.preload_n = [(g[Y] * x2 - g[A]) / det, (g[A] - g[Y] * x1) / det];
        l.preload_n_m = g[B];
        Ok(l)
    }

    /// The parameters.
    pub fn params(&self) -> &LauncherParams {
        &self.p
    }

    /// The mounts' static forces, N (negative: compressed, carrying).
    pub fn preloads_n(&self) -> [f64; 2] {
        self.preload_n
    }

    /// The same launcher without dampers (tests: energy is conserved).
    pub fn undamped(mut self) -> Self {
        self.damped = false;
        self
    }

    fn frame(&self, q: &Vec5, guide: &GuideBody, rider: Option<&Rider>) -> Frame {
        let (sa, ca) = q[A].sin_cos();
        let o = self.p.pivot_m;
        let alpha = self.p.elevation_rad + q[A] + q[B];
        let (s, c) = alpha.sin_cos();
        let mut f = Frame {
            r_o: [ca * o[0] - sa * o[1], sa * o[0] + ca * o[1]],
            e: [c, s],
            n: [-s, c],
            sa,
            ca,
            jg: [[0.0; 2]; N],
            jp: [[0.0; 2]; N],
            at_p: rider.map_or([0.0; 2], |r| Self::rider_at(q, r)),
        };
        f.jg = Self::jacobian(&f, guide.cg_m, false);
        f.jp = Self::jacobian(&f, f.at_p, true);
        f
    }

    /// Jacobian columns of a point at (along, across) on the guide; with
    /// `rides` its `ξ` column is `e` (the rocket), else zero.
    fn jacobian(f: &Frame, at: [f64; 2], rides: bool) -> Col {
        let on = add(add([0.0; 2], f.n, at[0]), f.e, -at[1]);
        let mut j = [[0.0; 2]; N];
        j[Y] = [0.0, 1.0];
        j[A] = add(perp(f.r_o), on, 1.0);
        j[B] = on;
        if rides {
            j[XI] = f.e;
        }
        j
    }

    fn add_point(m: &mut Mat5, mass: f64, j: &Col) {
        for r in 0..N {
            for c in 0..N {
                m[(r, c)] += mass * dot(j[r], j[c]);
            }
        }
    }

    /// The rocket's coordinates that are not free: both without a rider;
    /// `ξ` while the detent holds it (its roll is free: `assumed:`, a
    /// detent holds along the guide, and the roll is decoupled in the
    /// plane, so the spin at exit is the motor's from ignition).
    fn locked(rider: Option<&Rider>) -> &'static [usize] {
        match rider {
            None => &[XI, PHI],
            Some(r) if r.held => &[XI],
            Some(_) => &[],
        }
    }

    /// The rider's place: (along, across).
    fn rider_at(q: &Vec5, r: &Rider) -> [f64; 2] {
        [q[XI], r.across_m]
    }

    /// `M(q)`; without a rider `ξ` and `φ` get decoupled unit rows.
    pub fn mass_matrix(&self, q: &Vec5, guide: &GuideBody, rider: Option<&Rider>) -> Mat5 {
        self.mass_matrix_f(&self.frame(q, guide, rider), guide, rider)
    }

    fn mass_matrix_f(&self, f: &Frame, guide: &GuideBody, rider: Option<&Rider>) -> Mat5 {
        let mut m = Mat5::zeros();
        m[(Y, Y)] += self.p.platform_kg;
        m[(A, A)] += self.p.platform_inertia_kg_m2;
        Self::add_point(&mut m, guide.mass_kg, &f.jg);
        let mut pitch = guide.inertia_kg_m2;
        if let Some(r) = rider {
            Self::add_point(&mut m, r.mass_kg, &f.jp);
            pitch += r.pitch_inertia_kg_m2;
            m[(PHI, PHI)] += r.roll_inertia_kg_m2;
        }
        for &k in Self::locked(rider) {
            for j in 0..N {
                m[(k, j)] = 0.0;
                m[(j, k)] = 0.0;
            }
            m[(k, k)] = 1.0;
        }
        for (i, j) in [(A, A), (A, B), (B, A), (B, B)] {
            m[(i, j)] += pitch;
        }
        m
    }

    /// `h(q, q̇) = Σ m Jᵀ J̇ q̇`: the centripetal and Coriolis terms.
    pub fn velocity_terms(
        &self,
        q: &Vec5,
        qd: &Vec5,
        guide: &GuideBody,
        rider: Option<&Rider>,
    ) -> Vec5 {
        self.velocity_terms_f(&self.frame(q, guide, rider), qd, guide, rider)
    }

    fn velocity_terms_f(
        &self,
        f: &Frame,
        qd: &Vec5,
        guide: &GuideBody,
        rider: Option<&Rider>,
    ) -> Vec5 {
        let (ad, alphad) = (qd[A], qd[A] + qd[B]);
        let c_o = [-ad * ad * f.r_o[0], -ad * ad * f.r_o[1]];
        let at = |p: [f64; 2]| add(add([0.0; 2], f.e, p[0]), f.n, p[1]);
        let mut h = Vec5::zeros();
        let mut project = |mass: f64, j: &Col, c: [f64; 2]| {
            for i in 0..N {
                h[i] += mass * dot(j[i], c);
            }
        };
        let c_g = add(c_o, at(guide.cg_m), -alphad * alphad);
        project(guide.mass_kg, &f.jg, c_g);
        if let Some(r) = rider {
            let p = f.at_p;
            let c_p = add(
                add(c_o, at(p), -alphad * alphad),
                f.n,
                2.0 * qd[XI] * alphad,
            );
            project(r.mass_kg, &f.jp, c_p);
        }
        for &k in Self::locked(rider) {
            h[k] = 0.0;
        }
        h
    }

    /// The generalised force of gravity.
    fn gravity(&self, q: &Vec5, guide: &GuideBody, rider: Option<&Rider>) -> Vec5 {
        self.gravity_f(&self.frame(q, guide, rider), guide, rider)
    }

    fn gravity_f(&self, f: &Frame, guide: &GuideBody, rider: Option<&Rider>) -> Vec5 {
        let g = self.p.gravity_m_per_s2;
        let mut out = Vec5::zeros();
        out[Y] -= self.p.platform_kg * g;
        let mut weigh = |mass: f64, j: &Col| {
            for i in 0..N {
                out[i] -= mass * g * j[i][1];
            }
        };
        weigh(guide.mass_kg, &f.jg);
        if let Some(r) = rider {
            weigh(r.mass_kg, &f.jp);
        }
        out
    }

    /// Mount `i`'s deflection and its rate.
    pub fn mount_deflection(&self, i: usize, q: &Vec5, qd: &Vec5, base: &Base) -> (f64, f64) {
        self.deflection(i, q[A].sin_cos(), q, qd, base)
    }

    fn deflection(
        &self,
        i: usize,
        (sa, ca): (f64, f64),
        q: &Vec5,
        qd: &Vec5,
        base: &Base,
    ) -> (f64, f64) {
        let x = self.p.mounts[i].x_m;
        (
            q[Y] + x * sa - base.s_m[i],
            qd[Y] + x * ca * qd[A] - base.rate_m_s[i],
        )
    }

    /// Mount `i`'s force on the platform, upwards, N (its static share
    /// included).
    pub fn mount_force_n(&self, i: usize, q: &Vec5, qd: &Vec5, base: &Base) -> f64 {
        self.mount_force(i, q[A].sin_cos(), q, qd, base)
    }

    fn mount_force(&self, i: usize, sc: (f64, f64), q: &Vec5, qd: &Vec5, base: &Base) -> f64 {
        let m = &self.p.mounts[i];
        let (d, dd) = self.deflection(i, sc, q, qd, base);
        let c = if self.damped {
            m.damping_n_s_per_m
        } else {
            0.0
        };
        -(self.preload_n[i] + m.stiffness_n_per_m * d + c * dd)
            + self.p.stops.force_n(d, dd, self.damped)
    }

    /// Every generalised force but the inertial ones: gravity, mounts,
    /// joint, thrust and the motor's roll moment.
    pub fn forces(
        &self,
        q: &Vec5,
        qd: &Vec5,
        guide: &GuideBody,
        rider: Option<&Rider>,
        base: &Base,
    ) -> Vec5 {
        self.forces_f(&self.frame(q, guide, rider), q, qd, guide, rider, base)
    }

    fn forces_f(
        &self,
        f: &Frame,
        q: &Vec5,
        qd: &Vec5,
        guide: &GuideBody,
        rider: Option<&Rider>,
        base: &Base,
    ) -> Vec5 {
        let mut out = self.gravity_f(f, guide, rider);
        let ca = f.ca;
        for i in 0..2 {
            let fi = self.mount_force(i, (f.sa, f.ca), q, qd, base);
            out[Y] += fi;
            out[A] += fi * self.p.mounts[i].x_m * ca;
        }
        let c31 = if self.damped {
            self.p.joint_damping_n_m_s_per_rad
        } else {
            0.0
        };
        out[B] -= self.preload_n_m + self.p.joint_stiffness_n_m_per_rad * q[B] + c31 * qd[B];
        if let Some(r) = rider {
            out[XI] += r.thrust_n;
            out[PHI] += r.roll_moment_n_m;
            // Held, the thrust reaches the launcher through the detent in
            // the rocket reading (the exhaust pushes the rigid pair); in
            // the guide reading it is internal to the pair.
            if self.p.thrust == ThrustReaction::Rocket {
                for i in [Y, A, B] {
                    out[i] += r.thrust_n * dot(f.jp[i], f.e);
                }
            }
        }
        out
    }

    /// `q̈` (the frozen-mass equations; `None` if `M` is not positive
    /// definite, which a validated profile cannot give).
    pub fn accelerations(
        &self,
        q: &Vec5,
        qd: &Vec5,
        guide: &GuideBody,
        rider: Option<&Rider>,
        base: &Base,
    ) -> Option<Vec5> {
        let f = self.frame(q, guide, rider);
        let m = self.mass_matrix_f(&f, guide, rider);
        let mut rhs = self.forces_f(&f, q, qd, guide, rider, base)
            - self.velocity_terms_f(&f, qd, guide, rider);
        for &k in Self::locked(rider) {
            rhs[k] = 0.0;
        }
        m.cholesky().map(|c| c.solve(&rhs))
    }

    /// Kinetic plus potential energy (gravity, the springs with their
    /// preloads), J, the mounts' lower ends at `base`.
    pub fn energy(
        &self,
        q: &Vec5,
        qd: &Vec5,
        guide: &GuideBody,
        rider: Option<&Rider>,
        base: &Base,
    ) -> f64 {
        let m = self.mass_matrix(q, guide, rider);
        let mut t = 0.5 * (qd.transpose() * m * qd)[0];
        for &k in Self::locked(rider) {
            t -= 0.5 * qd[k] * qd[k];
        }
        let f = self.frame(q, guide, rider);
        let g = self.p.gravity_m_per_s2;
        let height = |at: [f64; 2]| q[Y] + f.r_o[1] + at[0] * f.e[1] + at[1] * f.n[1];
        let mut v = g * (self.p.platform_kg * q[Y] + guide.mass_kg * height(guide.cg_m));
        if let Some(r) = rider {
            v += g * r.mass_kg * height(Self::rider_at(q, r));
        }
        for i in 0..2 {
            let (d, _) = self.mount_deflection(i, q, qd, base);
            v += self.preload_n[i] * d
                + 0.5 * self.p.mounts[i].stiffness_n_per_m * d * d
                + self.p.stops.energy_j(d);
        }
        v += self.preload_n_m * q[B] + 0.5 * self.p.joint_stiffness_n_m_per_rad * q[B] * q[B];
        t + v
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A launcher of the WW-4's class (round figures for the tests; the
    /// profile cites its own).
    pub(crate) fn params(thrust: ThrustReaction) -> LauncherParams {
        LauncherParams {
            platform_kg: 400.0,
            platform_inertia_kg_m2: 60.0,
            mounts: [
                MountParams {
                    x_m: 0.5,
                    stiffness_n_per_m: 4.0e5,
                    damping_n_s_per_m: 4.0e3,
                },
                MountParams {
                    x_m: -0.4,
                    stiffness_n_per_m: 3.0e5,
                    damping_n_s_per_m: 3.0e3,
                },
            ],
            stops: MountStops::NONE,
            pivot_m: [0.1, 0.45],
            guide_kg: 80.0,
            guide_inertia_kg_m2: 25.0,
            guide_cg_m: [0.2, 0.05],
            joint_stiffness_n_m_per_rad: 2.0e5,
            joint_damping_n_m_s_per_rad: 800.0,
            elevation_rad: 10f64.to_radians(),
            gravity_m_per_s2: 9.80665,
            thrust,
        }
    }

    pub(crate) fn guide(p: &LauncherParams) -> GuideBody {
        GuideBody {
            mass_kg: p.guide_kg,
            cg_m: p.guide_cg_m,
            inertia_kg_m2: p.guide_inertia_kg_m2,
        }
        .with(10.0, [0.1, 0.12], 0.8)
    }

    pub(crate) fn rider(thrust_n: f64) -> Rider {
        Rider {
            mass_kg: 10.0,
            pitch_inertia_kg_m2: 1.2,
            roll_inertia_kg_m2: 5.5e-3,
            across_m: -0.12,
            thrust_n,
            roll_moment_n_m: 0.6,
            held: false,
        }
    }

    fn launcher(t: ThrustReaction) -> (Launcher, GuideBody) {
        let p = params(t);
        let g = guide(&p);
        let l = Launcher::new(p, &g, Some((&rider(0.0), -0.3))).expect("stands");
        (l, g)
    }

    #[test]
    fn the_loaded_launcher_rests_at_q_zero_on_its_preloads() {
        // Held by its detent the rocket is part of the guide: the same
        // preloads as with it riding at ξ₀, and no motion.
        let (l, g) = launcher(ThrustReaction::Rocket);
        let r = rider(0.0);
        let held = g.with(r.mass_kg, [-0.3, r.across_m], r.pitch_inertia_kg_m2);
        let lh = Launcher::new(*l.params(), &held, None).expect("stands");
        for (a, b) in l.preloads_n().iter().zip(lh.preloads_n()) {
            assert!((a - b).abs() < 1e-9 * a.abs(), "{a} {b}");
        }
        assert!((l.preload_n_m - lh.preload_n_m).abs() < 1e-9 * l.preload_n_m.abs());
        let qdd = lh
            .accelerations(
                &Vec5::zeros(),
                &Vec5::zeros(),
                &held,
                None,
                &Base::default(),
            )
            .expect("M > 0");
        assert!(qdd.amax() < 1e-10, "{qdd}");
        let weight = (400.0 + 80.0 + 10.0 + 10.0) * 9.80665;
        let [f1, f2] = l.preloads_n();
        assert!((f1 + f2 + weight).abs() < 1e-9 * weight, "{f1} {f2}");
        assert!(f1 < 0.0 && f2 < 0.0, "both mounts carry: {f1} {f2}");
        // Released without thrust, it slides down the elevated guide.
        let mut q = Vec5::zeros();
        q[XI] = -0.3;
        let qdd = l
            .accelerations(&q, &Vec5::zeros(), &g, Some(&r), &Base::default())
            .expect("M > 0");
        assert!(qdd[XI] < -1.5, "{qdd}");
    }

    #[test]
    fn the_velocity_terms_are_the_christoffel_form_of_the_mass_matrix() {
        let (l, g) = launcher(ThrustReaction::Rocket);
        let r = rider(0.0);
        let q = Vec5::from([0.004, -0.02, 0.03, 0.7, 1.3]);
        let qd = Vec5::from([0.3, -1.1, 2.4, 25.0, 40.0]);
        let eps = 1e-6;
        // dM/dq_k by central differences.
        let dm: Vec<Mat5> = (0..N)
            .map(|k| {
                let (mut hi, mut lo) = (q, q);
                hi[k] += eps;
                lo[k] -= eps;
                (l.mass_matrix(&hi, &g, Some(&r)) - l.mass_matrix(&lo, &g, Some(&r))) / (2.0 * eps)
            })
            .collect();
        let mut h = Vec5::zeros();
        for i in 0..N {
            for j in 0..N {
                for k in 0..N {
                    h[i] += (dm[k][(i, j)] - 0.5 * dm[i][(j, k)]) * qd[j] * qd[k];
                }
            }
        }
        let ours = l.velocity_terms(&q, &qd, &g, Some(&r));
        let scale = ours.amax();
        assert!(scale > 1.0, "{ours}");
        assert!((ours - h).amax() < 1e-6 * scale, "{ours} vs {h}");
    }

    fn rk4(
        l: &Launcher,
        g: &GuideBody,
        r: Option<&Rider>,
        s: (Vec5, Vec5),
        h: f64,
    ) -> (Vec5, Vec5) {
        let b = Base::default();
        let f = |q: &Vec5, qd: &Vec5| l.accelerations(q, qd, g, r, &b).expect("M > 0");
        let (q, qd) = s;
        let k1 = (qd, f(&q, &qd));
        let k2 = (
            qd + k1.1 * h / 2.0,
            f(&(q + k1.0 * h / 2.0), &(qd + k1.1 * h / 2.0)),
        );
        let k3 = (
            qd + k2.1 * h / 2.0,
            f(&(q + k2.0 * h / 2.0), &(qd + k2.1 * h / 2.0)),
        );
        let k4 = (qd + k3.1 * h, f(&(q + k3.0 * h), &(qd + k3.1 * h)));
        (
            q + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0),
            qd + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0),
        )
    }

    #[test]
    fn with_the_dampers_off_energy_is_conserved() {
        for t in [ThrustReaction::Rocket, ThrustReaction::Guide] {
            let (l, g) = launcher(t);
            let l = l.undamped();
            let r = Rider {
                roll_moment_n_m: 0.0,
                ..rider(0.0)
            };
            let mut s = (
                Vec5::from([0.002, 0.01, -0.01, -0.3, 0.0]),
                Vec5::from([0.05, -0.2, 0.4, 3.0, 10.0]),
            );
            let e0 = l.energy(&s.0, &s.1, &g, Some(&r), &Base::default());
            let mut worst: f64 = 0.0;
            for _ in 0..2000 {
                s = rk4(&l, &g, Some(&r), s, 1e-4);
                let e = l.energy(&s.0, &s.1, &g, Some(&r), &Base::default());
                worst = worst.max((e - e0).abs());
            }
            // The rider's 45 J of kinetic energy exchanged with gravity
            // and the mounts: kept to 1e-9 J over 0.2 s.
            assert!(
                worst < 1e-9 * e0.abs().max(1.0),
                "{t:?}: {worst} J of {e0} J"
            );
        }
    }

    #[test]
    fn thrust_on_the_rocket_alone_leaves_a_resting_launcher_unmoved_the_printed_reading_does_not() {
        for t in [ThrustReaction::Rocket, ThrustReaction::Guide] {
            let mut p = params(t);
            p.gravity_m_per_s2 = 0.0;
            let g = guide(&p);
            let r = Rider {
                across_m: 0.0,
                roll_moment_n_m: 0.0,
                ..rider(5000.0)
            };
            let l = Launcher::new(p, &g, Some((&r, 0.2))).expect("stands");
            let mut q = Vec5::zeros();
            q[XI] = 0.2;
            let qdd = l
                .accelerations(&q, &Vec5::zeros(), &g, Some(&r), &Base::default())
                .expect("M > 0");
            let launcher = qdd[Y].abs() + qdd[A].abs() + qdd[B].abs();
            match t {
                ThrustReaction::Rocket => {
                    assert!(launcher < 1e-9, "{qdd}");
                    assert!((qdd[XI] - 500.0).abs() < 1e-9, "{qdd}");
                }
                ThrustReaction::Guide => {
                    assert!(qdd[Y].abs() > 1.0 && qdd[B].abs() > 1.0, "{qdd}");
                    // The guide recoils: the relative acceleration is more.
                    assert!(qdd[XI] > 500.0, "{qdd}");
                }
            }
        }
    }

    #[test]
    fn without_a_rider_the_rockets_coordinates_stay_put_and_the_pack_adds_inertia() {
        let (l, g) = launcher(ThrustReaction::Rocket);
        let qdd = l
            .accelerations(
                &Vec5::from([0.001, 0.0, 0.0, 0.0, 0.0]),
                &Vec5::zeros(),
                &g,
                None,
                &Base::default(),
            )
            .expect("M > 0");
        assert_eq!((qdd[XI], qdd[PHI]), (0.0, 0.0));
        assert!(qdd[Y] < 0.0, "a raised platform falls back: {qdd}");
        let bare = guide(&params(ThrustReaction::Rocket));
        let loaded = bare.with(10.0, [0.5, 0.0], 1.0);
        assert!(loaded.inertia_kg_m2 > bare.inertia_kg_m2 + 1.0);
        assert!((loaded.mass_kg - bare.mass_kg - 10.0).abs() < 1e-12);
    }

    #[test]
    fn a_held_rocket_is_part_of_the_guide_and_its_thrust_loads_the_launcher_through_the_detent() {
        let (l, g) = launcher(ThrustReaction::Rocket);
        let held = Rider {
            held: true,
            ..rider(0.0)
        };
        let folded = g.with(
            held.mass_kg,
            [-0.3, held.across_m],
            held.pitch_inertia_kg_m2,
        );
        let mut q = Vec5::from([0.001, -0.002, 0.003, -0.3, 0.0]);
        let qd = Vec5::from([0.01, 0.2, -0.1, 0.0, 0.0]);
        let b = Base::default();
        let a = l
            .accelerations(&q, &qd, &g, Some(&held), &b)
            .expect("M > 0");
        let mut q0 = q;
        q0[XI] = 0.0;
        let f = l.accelerations(&q0, &qd, &folded, None, &b).expect("M > 0");
        let body = |v: Vec5| Vec5::from([v[Y], v[A], v[B], 0.0, 0.0]);
        assert!((body(a) - body(f)).amax() < 1e-9 * f.amax(), "{a} vs {f}");
        assert_eq!(a[XI], 0.0);
        // Its roll is free: the motor's moment spins it in the detent.
        assert!(a[PHI] > 0.0, "{a}");
        q[XI] = -0.3;
        let pushing = Rider {
            thrust_n: 1000.0,
            ..held
        };
        let p = l
            .accelerations(&q, &qd, &g, Some(&pushing), &b)
            .expect("M > 0");
        assert!((p[Y] - a[Y]).abs() > 0.1, "{p} vs {a}");
        let (lg, _) = launcher(ThrustReaction::Guide);
        let pg = lg
            .accelerations(&q, &qd, &g, Some(&pushing), &b)
            .expect("M > 0");
        let ag = lg
            .accelerations(&q, &qd, &g, Some(&held), &b)
            .expect("M > 0");
        assert!(
            (pg - ag).amax() < 1e-12,
            "internal to the pair: {pg} vs {ag}"
        );
    }

    #[test]
    fn mounts_at_one_place_are_refused() {
        let mut p = params(ThrustReaction::Rocket);
        p.mounts[1].x_m = p.mounts[0].x_m;
        let e = Launcher::new(p, &guide(&p), None).expect_err("no pitch support");
        assert!(e.contains("the mounts are both at 0.5 m"), "{e}");
    }
}
