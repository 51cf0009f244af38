//! The coupled BM-21 model as an [`rt_core::Model`]: the vertical 5 DOF
//! ([`super::vertical`]) and the horizontal 3 DOF on low-speed tyres
//! ([`super::horizontal`]) integrated together with classical RK4 in
//! sub-steps of the tick, the tyres loaded by the vertical model's tyre
//! deflections, driven by the three-phase firing force of each rocket at its
//! tube; after each rocket leaves its tube the vehicle loses its mass,
//! weight and kinetic energy (inverse mass matrices per rounds-gone count
//! about the fixed reference point, whose off-diagonal terms are the centre
//! of gravity's shift; the weight removed at the tube as a step force), and
//! the launcher's state at that sub-step is kept for the round's flight.
//! Parameters: [`super::params`]. Assumed (NOTES.md): the tube pack layout
//! beyond tube 1 and the firing order.
//!
//! Sub-steps: 0.5 ms at a 1 ms tick, so the force's phase boundaries (0,
//! 0.025 s, 0.121 s, 0.241 s) fall on sub-step boundaries (a force that
//! jumps inside an RK4 step costs the method its order,
//! `../shared/notes/models.md`); the fastest pole (the front axle's roll on
//! its tyres, ~−1 400 1/s) gives |λh| ≈ 0.7, well inside RK4's stability
//! region. 0.1 ms sub-steps cost five times as much and change the pitch
//! response by 0.03 % of its peak (test `half_millisecond_sub_steps_agree_with_a_tenth`).

use nalgebra::DMatrix;

use rt_core::frame::{BodyKinematics, STANDARD_GRAVITY_M_PER_S2};
use rt_core::model::{LinearisedModel, Model, ModelOutput, ModelRefusal, RoundExit};

use super::horizontal::{HorizontalState, axpy, derivative_with_loads};
use super::params::direction;
pub use super::params::{Bm21Params, MAX_ACTIVE, TUBES, pack_points};
use super::tyre::standstill_stiffness;
use super::vertical::{VerticalParams, generalised_force};

/// Per number of rockets gone (0..=40), the mass matrices of the vertical
/// (z, θ, ψ, z1, ψ1) and horizontal (X, Y, yaw) motion about the fixed
/// reference point (the loaded vehicle's CG): each rocket, a point mass at
/// its tube point (x, y, z), takes its kinetic energy ½ m_r |v_k|² with it.
/// Vertically v_k = g·q̇ with g = (1, −x, y) over (z, θ, ψ) (the gradient of
/// the point's height, as `generalised_force`) plus the horizontal
/// velocities of pitch (z θ̇) and roll (−z ψ̇); in the plane (Ẋ − y r,
/// Ẏ + x r). The diagonal is the parallel-axis update; the off-diagonal
/// terms are the centre of gravity moving away from the reference point
/// (seed 000 §3.1: mass, inertia and CG recalculated after each shot).
/// Left out, as the paper's two planes are separate models: the terms
/// between them (Ẋ with z θ̇, Ẏ with z ψ̇: the CG's height shift). With
/// them, Table 1's J_x and the assumed pack give a roll inertia about the
/// remaining CG that turns negative after 32 rounds — J_x seems not to hold
/// the rockets as this pack places them (NOTES.md).
pub(crate) fn mass_matrices(p: &Bm21Params) -> Vec<(DMatrix<f64>, DMatrix<f64>)> {
    let (mut mv, _, _) = p.vertical.matrices();
    let mr = p.rocket_mass_kg;
    let mut mh = DMatrix::<f64>::from_diagonal(&nalgebra::DVector::from_vec(vec![
        p.horizontal.mass_kg,
        p.horizontal.mass_kg,
        p.horizontal.yaw_inertia,
    ]));
    let mut out = Vec::with_capacity(TUBES + 1);
    for n in 0..=TUBES {
        if n > 0 {
            let [x, y, z] = p.tube_points[p.order[n - 1].min(TUBES - 1)];
            let g = [1.0, -x, y];
            for i in 0..3 {
                for j in 0..3 {
                    mv[(i, j)] -= mr * g[i] * g[j];
                }
            }
            mv[(1, 1)] -= mr * z * z;
            mv[(2, 2)] -= mr * z * z;
            for g in [[1.0, 0.0, -y], [0.0, 1.0, x]] {
                for i in 0..3 {
                    for j in 0..3 {
                        mh[(i, j)] -= mr * g[i] * g[j];
                    }
                }
            }
        }
        out.push((mv.clone(), mh.clone()));
    }
    out
}

/// The first number of rounds gone (of those the salvo fires) after which
/// the vertical or the horizontal mass matrix is not positive definite —
/// the rockets would weigh more, or sit farther out, than the vehicle's
/// mass and inertias can hold — and which of the two.
pub fn check_masses(p: &Bm21Params) -> Result<(), (usize, &'static str)> {
    for (n, (mv, mh)) in mass_matrices(p)
        .iter()
        .enumerate()
        .take(p.rounds.min(TUBES) + 1)
    {
        if mv.clone().cholesky().is_none() {
            return Err((n, "vertical"));
        }
        if mh.clone().cholesky().is_none() {
            return Err((n, "horizontal"));
        }
    }
    Ok(())
}

/// The N × N array of a matrix.
fn square<const N: usize>(m: &DMatrix<f64>) -> [[f64; N]; N] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// The inverse mass matrices of the vertical and the horizontal motion.
type InverseMasses = ([[f64; 5]; 5], [[f64; 3]; 3]);

/// One tube's loads: the vertical generalised forces of a unit force along
/// it and of its rocket's weight, the horizontal load of the unit force.
type TubeLoads = ([f64; 5], [f64; 5], [f64; 3]);

/// The time derivative of (q, q̇, horizontal state): (q̇, q̈, d/dt h).
type Deriv = ([f64; 5], [f64; 5], HorizontalState);

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Shot {
    tube: usize,
    /// The laying it was fired at.
    laying: usize,
    /// The round's place in the salvo, from 1.
    round: u32,
    /// Sub-steps since ignition.
    age: u64,
}

/// The complete state (fixed size, `Copy`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Bm21State {
    q: [f64; 5],
    qd: [f64; 5],
    h: HorizontalState,
    shots: [Option<Shot>; MAX_ACTIVE],
    fired: usize,
    /// Rockets that have left their tube.
    gone: usize,
    /// The laying the launcher is at.
    laying: usize,
}

/// The BM-21 model.
pub struct Bm21Model {
    p: Bm21Params,
    k: [[f64; 5]; 5],
    c: [[f64; 5]; 5],
    /// Per number of rockets gone: the inverse mass matrices of the
    /// vertical (z, θ, ψ, z1, ψ1) and horizontal (X, Y, yaw) motion.
    inv_mass: Vec<InverseMasses>,
    /// Per laying and tube: the generalised force of a unit force along
    /// the tube and of the rocket's removed weight (vertical); the
    /// horizontal load of a unit force along the tube.
    unit: Vec<Vec<TubeLoads>>,
    damping: [[f64; 2]; 4],
    /// Per number of rockets gone: their removed weight Σ Q_w as a
    /// generalised force…
    weight_q: Vec<[f64; 5]>,
    /// …and the static displacement it causes, K⁻¹ Σ Q_w (the new
    /// equilibrium the vehicle settles at).
    static_q: Vec<[f64; 5]>,
    s: Bm21State,
    h_s: f64,
    /// Rounds that left their tube in the last step, oldest first, not yet
    /// taken ([`Model::take_round_exit`]); at most `MAX_ACTIVE` per step.
    exits: [Option<RoundExit>; MAX_ACTIVE],
}

impl Bm21Model {
    /// Builds the model; everything it needs is allocated here.
    pub fn new(p: Bm21Params) -> Self {
        let (_, cm, km) = p.vertical.matrices();
        let mr = p.rocket_mass_kg;
        let inv = |m: &DMatrix<f64>| m.clone().try_inverse().unwrap_or_else(|| m.clone());
        // (A profile whose matrices are not positive definite is refused at
        // load, `check_masses`; the fallback only keeps `new` infallible.)
        let inv_mass: Vec<InverseMasses> = mass_matrices(&p)
            .iter()
            .map(|(mv, mh)| (square::<5>(&inv(mv)), square::<3>(&inv(mh))))
            .collect();
        let w = mr * STANDARD_GRAVITY_M_PER_S2;
        let unit: Vec<Vec<TubeLoads>> = (0..p.layings.len().max(1))
            .map(|l| {
                let (el, tr) = p.laying(l);
                let u = direction(el, tr);
                p.tube_points
                    .iter()
                    .map(|r| {
                        let hz = [u[0], u[1], r[0] * u[1] - r[1] * u[0]];
                        (
                            generalised_force(*r, u),
                            generalised_force(*r, [0.0, 0.0, w]),
                            hz,
                        )
                    })
                    .collect()
            })
            .collect();
        let h_s = p.dt_ns as f64 * 1e-9 / p.substeps as f64;
        // Per number of rockets gone: their removed weight as one
        // generalised force, and the static displacement it causes.
        let k_inv = km.clone().try_inverse();
        let mut weight_q = Vec::with_capacity(TUBES + 1);
        let mut static_q = Vec::with_capacity(TUBES + 1);
        let mut acc = [0.0f64; 5];
        for n in 0..=TUBES {
            if n > 0 {
                let (_, gw, _) = &unit[0][p.order[n - 1].min(TUBES - 1)];
                for i in 0..5 {
                    acc[i] += gw[i];
                }
            }
            weight_q.push(acc);
            let x = k_inv
                .as_ref()
                .map(|ki| ki * nalgebra::DVector::from_column_slice(&acc));
            static_q.push(std::array::from_fn(|i| x.as_ref().map_or(0.0, |x| x[i])));
        }
        Self {
            weight_q,
            static_q,
            k: square::<5>(&km),
            c: square::<5>(&cm),
            inv_mass,
            unit,
            damping: p.horizontal.damping(),
            s: Bm21State::default(),
            h_s,
            exits: [None; MAX_ACTIVE],
            p,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &Bm21Params {
        &self.p
    }

    /// Body pitch θ (nose down), rad.
    pub fn pitch(&self) -> f64 {
        self.s.q[1]
    }

    /// Body pitch from the static equilibrium of the vehicle as it is now
    /// (the weight of the rockets gone removed): the bounce angle of seed
    /// 000's Table 2.
    pub fn bounce_angle(&self) -> f64 {
        self.s.q[1] - self.static_q[self.s.gone][1]
    }

    /// The launcher's state as a rocket leaves tube `tube` (0-based) now:
    /// the tube's elevation and traverse with the body's pitch and yaw
    /// added (θ nose down lowers the tube), the body's rates about the
    /// tube, the muzzle's velocity (body velocity plus ω × r to a muzzle
    /// `tube_length_m` along the tube from its force point), for the
    /// rocket's flight. Small angles; the muzzle height is the force
    /// point's height plus the tube's rise, over an assumed 1.2 m CG height.
    pub fn exit_state(&self, tube: usize, tube_length_m: f64) -> super::flight::LaunchState {
        self.exit_state_of(&self.s, tube, self.s.laying, tube_length_m)
    }

    fn exit_state_of(
        &self,
        s: &Bm21State,
        tube: usize,
        laying: usize,
        tube_length_m: f64,
    ) -> super::flight::LaunchState {
        let (elevation, traverse) = self.p.laying(laying);
        let u = direction(elevation, traverse);
        let r0 = self.p.tube_points[tube.min(TUBES - 1)];
        let r: [f64; 3] = std::array::from_fn(|i| r0[i] + tube_length_m * u[i]);
        let w = [s.qd[2], s.qd[1], s.h.v[2]];
        let v = [s.h.v[0], s.h.v[1], s.qd[0]];
        let tip = [
            v[0] + w[1] * r[2] - w[2] * r[1],
            v[1] + w[2] * r[0] - w[0] * r[2],
            v[2] + w[0] * r[1] - w[1] * r[0],
        ];
        // Rotate the vehicle-frame velocity into the earth frame of the
        // flight model (x downrange at zero traverse: the vehicle's x).
        super::flight::LaunchState {
            elevation_rad: elevation - s.q[1],
            traverse_rad: traverse - s.h.q[2],
            pitch_rate_rad_s: -s.qd[1],
            yaw_rate_rad_s: -s.h.v[2],
            tip_velocity_m_s: tip,
            height_m: (1.2 + r[2]).max(0.0),
        }
    }

    /// Rockets fired since the last reset.
    pub fn fired(&self) -> usize {
        self.s.fired
    }

    /// Loads per tyre at each position from the vertical deflections, N.
    fn tyre_loads(&self, q: &[f64; 5], qd: &[f64; 5]) -> [f64; 4] {
        let v = &self.p.vertical;
        let (b, sb) = (v.b, v.tyre_half_track);
        // Tyre extensions (positive = unloading): front z1 ∓ Bψ1, rear
        // z + bθ ∓ Bψ.
        let ext = [
            (q[3] - sb * q[4], qd[3] - sb * qd[4]),
            (q[3] + sb * q[4], qd[3] + sb * qd[4]),
            (q[0] + b * q[1] - sb * q[2], qd[0] + b * qd[1] - sb * qd[2]),
            (q[0] + b * q[1] + sb * q[2], qd[0] + b * qd[1] + sb * qd[2]),
        ];
        std::array::from_fn(|i| {
            let (e, ed) = ext[i];
            self.p.horizontal.load_n[i] - v.k_tyre[i] * e - v.c_tyre[i] * ed
        })
    }

    /// Generalised forces `dt_extra` seconds after the stored shot ages:
    /// vertical Q (the rockets gone no longer weigh on the vehicle) and the
    /// horizontal load.
    fn forces(&self, s: &Bm21State, dt_extra: f64) -> ([f64; 5], [f64; 3]) {
        let mut qv = self.weight_q[s.gone];
        let mut lh = [0.0; 3];
        for shot in s.shots.iter().flatten() {
            let t = shot.age as f64 * self.h_s + dt_extra;
            let f = self.p.force.along_tube(t);
            let (gv, _, gh) = &self.unit[shot.laying][shot.tube];
            for i in 0..5 {
                qv[i] += gv[i] * f;
            }
            for i in 0..3 {
                lh[i] += gh[i] * f;
            }
        }
        (qv, lh)
    }

    /// Derivatives of (q, qd, h) at `s` with forces evaluated `dt_extra`
    /// after the stored shot ages; also the accelerations.
    fn deriv(&self, s: &Bm21State, dt_extra: f64) -> Deriv {
        let (qv, lh) = self.forces(s, dt_extra);
        let (mv, mh) = &self.inv_mass[s.gone];
        let mut f = qv;
        for (i, fi) in f.iter_mut().enumerate() {
            for j in 0..5 {
                *fi -= self.k[i][j] * s.q[j] + self.c[i][j] * s.qd[j];
            }
        }
        let qdd: [f64; 5] = std::array::from_fn(|i| (0..5).map(|j| mv[i][j] * f[j]).sum());
        let fz = self.tyre_loads(&s.q, &s.qd);
        let (dh, _) = derivative_with_loads(&self.p.horizontal, &self.damping, &s.h, &lh, &fz, mh);
        (s.qd, qdd, dh)
    }

    fn add(s: &Bm21State, k: &Deriv, h: f64) -> Bm21State {
        let mut o = *s;
        for i in 0..5 {
            o.q[i] += h * k.0[i];
            o.qd[i] += h * k.1[i];
        }
        o.h = axpy(&s.h, &k.2, h);
        o
    }

    /// RK4 sub-step `n` of the tick; `k1` is the derivative at the present state.
    fn substep(&mut self, n: u32, k1: Deriv) {
        let h = self.h_s;
        let s = self.s;
        let k2 = self.deriv(&Self::add(&s, &k1, 0.5 * h), 0.5 * h);
        let k3 = self.deriv(&Self::add(&s, &k2, 0.5 * h), 0.5 * h);
        let k4 = self.deriv(&Self::add(&s, &k3, h), h);
        let mut o = s;
        for i in 0..5 {
            o.q[i] += h / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
            o.qd[i] += h / 6.0 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
        }
        // (k1 + 2k2 + 2k3 + k4) componentwise, then s + h/6 · that.
        let hk = axpy(&axpy(&axpy(&k1.2, &k2.2, 2.0), &k3.2, 2.0), &k4.2, 1.0);
        o.h = axpy(&s.h, &hk, h / 6.0);
        // Age the shots; a rocket leaving its tube leaves the vehicle, and
        // the launcher's state then is kept for its flight.
        let exit = (self.p.force.t_c_s / h).round() as u64;
        let end = (self.p.force.duration_s() / h).ceil() as u64;
        for k in 0..MAX_ACTIVE {
            let Some(mut shot) = o.shots[k] else {
                continue;
            };
            shot.age += 1;
            if shot.age == exit {
                o.gone += 1;
                let ls = self.exit_state_of(&o, shot.tube, shot.laying, self.p.tube_length_m);
                let (laid_elevation_rad, laid_traverse_rad) = self.p.laying(shot.laying);
                let e = RoundExit {
                    round: shot.round,
                    tube: shot.tube as u32 + 1,
                    laid_elevation_rad,
                    laid_traverse_rad,
                    offset_ns: ((n + 1) as f64 * h * 1e9).round() as u64,
                    elevation_rad: ls.elevation_rad,
                    traverse_rad: ls.traverse_rad,
                    pitch_rate_rad_s: ls.pitch_rate_rad_s,
                    yaw_rate_rad_s: ls.yaw_rate_rad_s,
                    tip_velocity_m_s: ls.tip_velocity_m_s,
                    height_m: ls.height_m,
                    muzzle_velocity_m_s: 0.0,
                    peak_pressure_pa: 0.0,
                    time_in_bore_s: 0.0,
                };
                if let Some(slot) = self.exits.iter_mut().find(|x| x.is_none()) {
                    *slot = Some(e);
                }
            }
            o.shots[k] = (shot.age < end.max(exit)).then_some(shot);
        }
        self.s = o;
    }

    /// The body's kinematics at the present state, whose derivative is `k1`.
    fn body(&self, k1: &Deriv) -> BodyKinematics {
        let s = &self.s;
        let (_, qdd, dh) = k1;
        let (roll, pitch, yaw) = (s.q[2], s.q[1], s.h.q[2]);
        let a = [dh.v[0], dh.v[1], qdd[0]];
        let f = rt_core::cueing::geometry::specific_force(roll, pitch, yaw, a);
        BodyKinematics {
            position_m: [s.h.q[0], s.h.q[1], s.q[0]],
            orientation_xyzw: rt_core::cueing::geometry::quaternion(roll, pitch, yaw),
            velocity_m_per_s: [s.h.v[0], s.h.v[1], s.qd[0]],
            angular_velocity_rad_per_s: [s.qd[2], s.qd[1], s.h.v[2]],
            acceleration_m_per_s2: a,
            angular_acceleration_rad_per_s2: [qdd[2], qdd[1], dh.v[2]],
            specific_force_m_per_s2: f,
        }
    }

    fn phase(&self) -> u32 {
        let h = self.h_s;
        self.s
            .shots
            .iter()
            .flatten()
            .map(|shot| {
                let t = shot.age as f64 * h;
                if t < self.p.force.t_k_s {
                    1
                } else if t < self.p.force.t_c_s {
                    2
                } else {
                    3
                }
            })
            .min()
            .unwrap_or(0)
    }
}

impl Model for Bm21Model {
    type State = Bm21State;

    fn name(&self) -> &'static str {
        "bm21"
    }

    fn dt_ns(&self) -> u64 {
        self.p.dt_ns
    }

    fn step(&mut self, out: &mut ModelOutput) {
        // Exits not taken by now belong to an earlier step: the executive
        // takes them after every step, so only a caller that does not care
        // leaves them.
        self.exits = [None; MAX_ACTIVE];
        // The derivative at the tick's time serves the output's
        // accelerations and the first sub-step's first stage.
        let mut k1 = self.deriv(&self.s, 0.0);
        let body = self.body(&k1);
        // The launcher is fixed to the body (seed 000, section 2.1): its
        // kinematics are the body's; the pack's own point is for the cueing
        // stage's lever arm.
        *out = ModelOutput {
            truck: body,
            launcher: body,
            shot_index: self.s.fired as u32,
            firing_phase: self.phase(),
        };
        for n in 0..self.p.substeps {
            if n > 0 {
                k1 = self.deriv(&self.s, 0.0);
            }
            self.substep(n, k1);
        }
    }

    fn fire(&mut self) -> Result<(), ModelRefusal> {
        self.fire_laid(0)
    }

    /// Re-lays the launcher first if `laying` is not the present one: only
    /// with no round in a tube, and instantly (the laying drive's motion is
    /// not modelled; the vehicle stays at its equilibrium).
    fn fire_laid(&mut self, laying: u8) -> Result<(), ModelRefusal> {
        let l = laying as usize;
        if l >= self.unit.len() {
            return Err(ModelRefusal::UnknownLaying { laying });
        }
        if l != self.s.laying && self.s.shots.iter().flatten().any(|_| true) {
            return Err(ModelRefusal::LayingWhileFiring);
        }
        if self.s.fired >= self.p.rounds.min(TUBES) {
            return Err(ModelRefusal::NoRoundsLeft);
        }
        let Some(slot) = self.s.shots.iter_mut().find(|s| s.is_none()) else {
            return Err(ModelRefusal::TooManyActiveLaunches {
                capacity: MAX_ACTIVE as u32,
            });
        };
        self.s.laying = l;
        *slot = Some(Shot {
            tube: self.p.order[self.s.fired].min(TUBES - 1),
            laying: l,
            round: self.s.fired as u32 + 1,
            age: 0,
        });
        self.s.fired += 1;
        Ok(())
    }

    fn abort(&mut self) {}

    fn reset(&mut self) {
        self.s = Bm21State::default();
        self.exits = [None; MAX_ACTIVE];
    }

    fn take_round_exit(&mut self) -> Option<RoundExit> {
        self.exits.iter_mut().find_map(Option::take)
    }

    fn state(&self) -> Bm21State {
        self.s
    }

    fn restore(&mut self, state: &Bm21State) {
        self.s = *state;
    }

    fn state_is_finite(&self) -> bool {
        let s = &self.s;
        s.q.iter()
            .chain(&s.qd)
            .chain(&s.h.q)
            .chain(&s.h.v)
            .all(|v| v.is_finite())
            && s.h.tyres.iter().all(|t| t.u.is_finite() && t.w.is_finite())
    }

    fn linearised(&self) -> LinearisedModel {
        // Vertical 5 DOF as derived; horizontal 3 DOF at standstill: each
        // tyre a carcass spring (slope / relaxation length) with its damping
        // at (x_i, y_i), which is exact for small motions of braked wheels.
        let (mv, cv, kv) = self.p.vertical.matrices();
        let hp = &self.p.horizontal;
        let mut m = DMatrix::zeros(8, 8);
        let mut c = DMatrix::zeros(8, 8);
        let mut k = DMatrix::zeros(8, 8);
        m.view_mut((0, 0), (5, 5)).copy_from(&mv);
        c.view_mut((0, 0), (5, 5)).copy_from(&cv);
        k.view_mut((0, 0), (5, 5)).copy_from(&kv);
        m[(5, 5)] = hp.mass_kg;
        m[(6, 6)] = hp.mass_kg;
        m[(7, 7)] = hp.yaw_inertia;
        for i in 0..4 {
            let [x, y] = hp.positions[i];
            let [kx, ky] = standstill_stiffness(&hp.tyre, hp.load_n[i]);
            let [cx, cy] = self.damping[i];
            let n = hp.count[i];
            // u = X − y r, w = Y + x r.
            for (kk, cc, g) in [(kx, cx, [1.0, 0.0, -y]), (ky, cy, [0.0, 1.0, x])] {
                for a in 0..3 {
                    for b in 0..3 {
                        k[(5 + a, 5 + b)] += n * kk * g[a] * g[b];
                        c[(5 + a, 5 + b)] += n * cc * g[a] * g[b];
                    }
                }
            }
        }
        let mut coordinates = VerticalParams::coordinates();
        coordinates.extend(["x surge [m]", "y sway [m]", "r yaw [rad]"].map(String::from));
        LinearisedModel {
            coordinates,
            mass: m,
            damping: c,
            stiffness: k,
        }
    }
}
