//! BM-21 vehicle, horizontal plane: 3 DOF (seed 000, section 2.3, eqs.
//! 14-16) — surge x, sway y, yaw r of the whole vehicle — on four lumped
//! tyre positions (front right/left, the rear tandem right/left counted
//! twice), with the low-speed tyre model of [`super::tyre`]. The wheels are
//! braked (a firing launcher), so a rim's sliding velocity is its velocity
//! over the ground.
//!
//! Eqs. 14-16 with the tyre positions of the vertical model (front at +a,
//! rear at −b, half track B, y to the left) give, for forces F_x,i, F_y,i in
//! the vehicle frame at (x_i, y_i):
//! `m ẍ = Σ F_x,i + F_ext,x`, `m ÿ = Σ F_y,i + F_ext,y`,
//! `I_z r̈ = Σ (x_i F_y,i − y_i F_x,i) + M_ext,z` — eq. 16 term for term
//! (its `+B(F_xfr + F_xrr) − B(F_xfl + F_xrl)` is `−y_i F_x,i` with y = ∓B).
//! Small yaw angles: the vehicle and ground axes are not distinguished
//! (a firing truck turns by milliradians).

use super::tyre::{
    TyreParams, TyreState, sliding_limits, standstill_stiffness, tyre_forces, tyre_rates,
};
use super::vertical::VerticalParams;

/// Parameters of the horizontal model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HorizontalParams {
    /// Total mass m = m_b + m1, kg (seed 000 Table 1; the paper does not
    /// say which mass eqs. 14-15 use: the whole vehicle moves).
    pub mass_kg: f64,
    /// Yaw inertia I_z, kg·m² (assumed: J_x + J_y of Table 1, the
    /// perpendicular-axis estimate for a long, flat mass distribution; the
    /// paper gives none).
    pub yaw_inertia: f64,
    /// Tyre positions (x, y) from the CG, m: front right, front left, rear
    /// right, rear left (Table 1: a, b, B).
    pub positions: [[f64; 2]; 4],
    /// Tyres at each position (1 front, 2 rear: the tandem lumped at b).
    pub count: [f64; 4],
    /// Static load per tyre at each position, N.
    pub load_n: [f64; 4],
    /// Tyre parameters.
    pub tyre: TyreParams,
    /// Carcass displacements at which each position's patch slides (at
    /// the static load), m; computed once.
    pub limits: [[f64; 2]; 4],
}

impl HorizontalParams {
    /// From Table 1 (via the vertical model's parameters) on tyres `tyre`.
    pub fn from_table_1(v: &VerticalParams, g: f64, tyre: TyreParams) -> Self {
        let (a, b, bt) = (v.a, v.b, v.tyre_half_track);
        let front_body = v.m_body * g * b / (a + b);
        let front = (front_body + v.m_axle * g) / 2.0;
        let rear = (v.m_body * g - front_body) / 4.0;
        let load_n = [front, front, rear, rear];
        Self {
            mass_kg: v.m_body + v.m_axle,
            yaw_inertia: v.j_body_x + v.j_body_y,
            positions: [[a, -bt], [a, bt], [-b, -bt], [-b, bt]],
            count: [1.0, 1.0, 2.0, 2.0],
            load_n,
            tyre,
            limits: load_n.map(|l| sliding_limits(&tyre, l)),
        }
    }

    /// Carcass damping coefficients per tyre at each position, N·s/m: the
    /// damping ratio times the critical damping of the carcass spring with
    /// the vehicle's mass shared over all tyres.
    pub fn damping(&self) -> [[f64; 2]; 4] {
        let tyres: f64 = self.count.iter().sum();
        let m_share = self.mass_kg / tyres;
        std::array::from_fn(|i| {
            let k = standstill_stiffness(&self.tyre, self.load_n[i]);
            [
                2.0 * self.tyre.damping_ratio * (k[0] * m_share).sqrt(),
                2.0 * self.tyre.damping_ratio * (k[1] * m_share).sqrt(),
            ]
        })
    }
}

/// State: x, y, r, their rates, and the carcass displacements of the four
/// tyre positions.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HorizontalState {
    /// x, y (m), r (rad).
    pub q: [f64; 3],
    /// ẋ, ẏ, ṙ.
    pub v: [f64; 3],
    /// Carcass displacements per position.
    pub tyres: [TyreState; 4],
}

/// Generalised external load: (F_x, F_y, M_z) in N and N·m.
pub type Load = [f64; 3];

/// The state's time derivative under `load` with the static tyre loads,
/// and the tyre forces (vehicle frame, per position, all tyres at that
/// position together).
pub fn derivative(
    p: &HorizontalParams,
    damping: &[[f64; 2]; 4],
    s: &HorizontalState,
    load: &Load,
) -> (HorizontalState, [[f64; 2]; 4]) {
    let inv = [
        [1.0 / p.mass_kg, 0.0, 0.0],
        [0.0, 1.0 / p.mass_kg, 0.0],
        [0.0, 0.0, 1.0 / p.yaw_inertia],
    ];
    derivative_with_loads(p, damping, s, load, &p.load_n, &inv)
}

/// As [`derivative`] with tyre loads `fz_n` per tyre at each position (from
/// the vertical model) and the present inverse mass matrix of (X, Y, yaw)
/// (full once rockets have gone: the centre of gravity moved off the
/// reference point).
pub fn derivative_with_loads(
    p: &HorizontalParams,
    damping: &[[f64; 2]; 4],
    s: &HorizontalState,
    load: &Load,
    fz_n: &[f64; 4],
    inv_mass: &[[f64; 3]; 3],
) -> (HorizontalState, [[f64; 2]; 4]) {
    let mut f = *load;
    let mut forces = [[0.0; 2]; 4];
    let mut d = HorizontalState {
        q: s.v,
        ..HorizontalState::default()
    };
    for i in 0..4 {
        let [xi, yi] = p.positions[i];
        // Rim velocity over the ground (braked wheels: all of it slides).
        let vx = s.v[0] - s.v[2] * yi;
        let vy = s.v[1] + s.v[2] * xi;
        let rates = tyre_rates(&p.tyre, &s.tyres[i], vx, vy, 0.0, p.limits[i]);
        let [fx, fy] = tyre_forces(&p.tyre, &s.tyres[i], fz_n[i].max(0.0), &rates, damping[i]);
        let (fx, fy) = (fx * p.count[i], fy * p.count[i]);
        forces[i] = [fx, fy];
        f[0] += fx;
        f[1] += fy;
        f[2] += xi * fy - yi * fx;
        d.tyres[i] = rates;
    }
    d.v = std::array::from_fn(|i| (0..3).map(|j| inv_mass[i][j] * f[j]).sum());
    (d, forces)
}

/// `s + h·k`, componentwise.
pub fn axpy(s: &HorizontalState, k: &HorizontalState, h: f64) -> HorizontalState {
    let mut o = *s;
    for i in 0..3 {
        o.q[i] += h * k.q[i];
        o.v[i] += h * k.v[i];
    }
    for i in 0..4 {
        o.tyres[i].u += h * k.tyres[i].u;
        o.tyres[i].w += h * k.tyres[i].w;
    }
    o
}

/// One classical RK4 step of `dt` under a load constant over the step.
pub fn rk4_step(
    p: &HorizontalParams,
    damping: &[[f64; 2]; 4],
    s: &HorizontalState,
    load: &Load,
    dt: f64,
) -> HorizontalState {
    let k1 = derivative(p, damping, s, load).0;
    let k2 = derivative(p, damping, &axpy(s, &k1, 0.5 * dt), load).0;
    let k3 = derivative(p, damping, &axpy(s, &k2, 0.5 * dt), load).0;
    let k4 = derivative(p, damping, &axpy(s, &k3, dt), load).0;
    let mut o = *s;
    let w = dt / 6.0;
    for i in 0..3 {
        o.q[i] += w * (k1.q[i] + 2.0 * k2.q[i] + 2.0 * k3.q[i] + k4.q[i]);
        o.v[i] += w * (k1.v[i] + 2.0 * k2.v[i] + 2.0 * k3.v[i] + k4.v[i]);
    }
    for i in 0..4 {
        o.tyres[i].u +=
            w * (k1.tyres[i].u + 2.0 * k2.tyres[i].u + 2.0 * k3.tyres[i].u + k4.tyres[i].u);
        o.tyres[i].w +=
            w * (k1.tyres[i].w + 2.0 * k2.tyres[i].w + 2.0 * k3.tyres[i].w + k4.tyres[i].w);
    }
    o
}
