//! The whole gun: the body on its tripod ([`super::mount`]), the bolt and
//! the grenade ([`super::cycle`], [`super::ballistics`]) from one
//! Lagrangian, integrated with the automatic's events located.
//!
//! # Derivation
//! Coordinates `Q = (q, x, l)`: the body's six (`q`: from static
//! equilibrium, small rotations), the bolt's travel `x` rearwards along the
//! barrel axis `e` from its closed position, the grenade's travel `l`
//! forwards from its seat. With `G(r)` the Jacobian of a body point
//! (`δ = G q`, [`Mount::point_jacobian`]), `r_b` and `r_g` the bolt's and
//! the grenade's centres of mass (closed, seated), `E = (0, 0, 0, e)` the
//! body's rotation about the barrel axis and `κ = 2π / twist` the rifling:
//!
//! ```text
//! T = ½ q̇ᵀ M_body q̇ + ½ m_b |G_b q̇ − e ẋ|²
//!   + ½ m_g |G_g q̇ + e l̇|² + ½ J_g (Eᵀ q̇ + κ l̇)² + ½ (φ − 1) m_g l̇²
//! ```
//!
//! (the grenade's spin `J_g` explicit, φ − 1 the rest of the secondary
//! works: gas motion, engraving), constant in the small-angle reading, so
//! Lagrange II gives `M Q̈ = F` with
//!
//! ```text
//! M_qq = M_body + m_b G_bᵀG_b + m_g G_gᵀG_g + J_g E Eᵀ
//! M_qx = −m_b G_bᵀ e,   M_xx = m_b
//! M_ql = m_g G_gᵀ e + J_g κ E,   M_ll = φ m_g + J_g κ²
//! ```
//!
//! The generalised forces: the feet and the gunner on `q`
//! ([`Mount::forces`]); on `x` the forces between bolt and body — spring,
//! buffer, feed, friction — and the gas on the case base `p S_b` and the
//! bolt's weight along the barrel `m_b g sin ε` (ε: elevation); on `l` the
//! gas `p S` and the grenade's weight `−m_g g sin ε`. Forces between a body
//! and the part sliding in it do work only through the relative coordinate,
//! so the spring, buffer and gas have no term in `q`: the mass matrix
//! carries their reaction to the body (the recoil), and the rifling's
//! reaction torque comes from the `J_g κ E` coupling.
//!
//! Configurations: a closed bolt rides with the body (`x` removed, its
//! mass stays in `M_qq`), so does a seated grenade (`l` removed); a grenade
//! that has left takes its mass with it; with `fixed_body` the body's rows
//! are removed (the gun clamped: the cycle alone). Each configuration's
//! `M⁻¹` is computed once, at construction.
//!
//! Impacts (rear stop, closing) are impulses `Λ` on `x` with restitution
//! `e`: `ẋ⁺ = −e ẋ⁻` needs `Λ = −(1 + e) ẋ⁻ / (M⁻¹)_xx`, and every other
//! velocity changes by `Λ (M⁻¹)_{·x}`: the body takes the blow.
//!
//! Gravity: the feet's preloads carry the loaded gun (body, closed bolt,
//! chambered grenade, full box: [`Mount::carrying`]); a round that leaves
//! the box, and the grenade that leaves the muzzle, take their weight off
//! the feet as a lifting generalised force at their places.
//!
//! Left out (second order in the small angles and rates): the gyroscopic
//! and Coriolis terms, the shift of the bolt's weight as it travels.

use nalgebra::{SMatrix, SVector, Vector3, Vector6};

use super::cycle::{CycleParams, CycleState, GUARDS, event};
use super::mount::{Mount, MountState};

/// Generalised coordinates: the body's six, the bolt, the grenade.
pub const N: usize = 8;
const X: usize = 6;
const L: usize = 7;

type Mat = SMatrix<f64, N, N>;
type Vec8 = SVector<f64, N>;

/// Where the round is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Seat {
    /// In the chamber, riding with the body.
    #[default]
    Seated,
    /// Moving in the bore.
    Moving,
    /// Left the muzzle (or none chambered).
    Gone,
}

/// The barrel and the moving parts' places on the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GunGeometry {
    /// Barrel elevation ε, rad (the axis in the firing plane x-z).
    pub elevation_rad: f64,
    /// The closed bolt's centre of mass from the body's, m.
    pub bolt_at_m: [f64; 3],
    /// The seated grenade's centre of mass from the body's, m.
    pub grenade_at_m: [f64; 3],
    /// The grenade's moment of inertia about its axis J_g, kg·m².
    pub grenade_spin_kg_m2: f64,
    /// Rifling twist: travel per turn, m.
    pub twist_m: f64,
    /// The box's rounds' centre of mass from the body's, m.
    pub box_at_m: [f64; 3],
    /// Rounds the box holds, the chambered one included.
    pub box_rounds: u32,
}

/// The whole gun's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GunState {
    /// The body.
    pub mount: MountState,
    /// The bolt and the round's gas (its `v`, `l`: the grenade's).
    pub cycle: CycleState,
    /// Where the round is.
    pub seat: Seat,
    /// Rounds left in the box (the chambered one not counted).
    pub in_box: u32,
}

/// The coupled gun.
#[derive(Clone, Debug)]
pub struct Gun {
    mount: Mount,
    cycle: CycleParams,
    geometry: GunGeometry,
    axis: Vector3<f64>,
    fixed_body: bool,
    /// Jacobians of the bolt's, the seated grenade's and the box's rounds'
    /// centres of mass.
    g_bolt: SMatrix<f64, 3, 6>,
    g_grenade: SMatrix<f64, 3, 6>,
    g_box: SMatrix<f64, 3, 6>,
    /// The body's rotation about the barrel axis, `E`.
    rot: Vector6<f64>,
    /// `2π / twist`.
    kappa: f64,
    /// Gravity along the barrel, rearwards positive, m/s².
    g_along: f64,
    /// The weight the feet's preloads carry that a round takes away when
    /// it leaves the box, and the grenade when it leaves the muzzle, as
    /// generalised (lifting) forces on the body (zero if the mount's
    /// preloads carry the body alone).
    lift_box: Vector6<f64>,
    lift_grenade: Vector6<f64>,
    /// The muzzle jet's generalised force per pascal, `−S G_gᵀ e`.
    thrust: Vector6<f64>,
    /// M⁻¹ per configuration: [rounds in the box][bolt free][seat].
    minv: Vec<[[Mat; 3]; 2]>,
}

fn seat_index(s: Seat) -> usize {
    match s {
        Seat::Seated => 0,
        Seat::Moving => 1,
        Seat::Gone => 2,
    }
}

#[derive(Clone, Copy, Debug, Default)]
struct Rates {
    qd: Vec8,
    qdd: Vec8,
    z: f64,
    gas_kg: f64,
    p: f64,
}

impl Gun {
    /// The gun; `fixed_body` clamps the body (the cycle alone).
    pub fn new(mount: Mount, cycle: CycleParams, geometry: GunGeometry, fixed_body: bool) -> Self {
        let e = Vector3::new(
            geometry.elevation_rad.cos(),
            0.0,
            geometry.elevation_rad.sin(),
        );
        let mut rot = Vector6::zeros();
        rot.fixed_rows_mut::<3>(3).copy_from(&e);
        let mut g = Self {
            g_bolt: Mount::point_jacobian(&geometry.bolt_at_m),
            g_grenade: Mount::point_jacobian(&geometry.grenade_at_m),
            g_box: Mount::point_jacobian(&geometry.box_at_m),
            rot,
            kappa: 2.0 * std::f64::consts::PI / geometry.twist_m,
            g_along: mount.params().gravity_m_per_s2 * geometry.elevation_rad.sin(),
            lift_box: Self::lift(&mount, cycle.round.projectile_kg, &geometry.box_at_m),
            lift_grenade: Self::lift(&mount, cycle.round.projectile_kg, &geometry.grenade_at_m),
            thrust: Mount::generalised(
                &(e * -cycle.round.bore_area_m2).into(),
                &geometry.grenade_at_m,
            ),
            mount,
            cycle,
            geometry,
            axis: e,
            fixed_body,
            minv: Vec::new(),
        };
        g.minv = (0..=geometry.box_rounds)
            .map(|n| {
                [false, true].map(|open| {
                    [Seat::Seated, Seat::Moving, Seat::Gone].map(|seat| {
                        g.mass(open, seat, n)
                            .try_inverse()
                            .unwrap_or_else(Mat::identity)
                    })
                })
            })
            .collect();
        g
    }

    /// The generalised force of a mass `m` at `at` no longer weighing on a
    /// mount whose preloads carry it.
    fn lift(mount: &Mount, m: f64, at: &[f64; 3]) -> Vector6<f64> {
        if mount.carries() {
            Mount::generalised(&[0.0, 0.0, m * mount.params().gravity_m_per_s2], at)
        } else {
            Vector6::zeros()
        }
    }

    /// The mass matrix of a configuration: the bolt free or not, where the
    /// round is, `n` rounds in the box (each the grenade's mass at the
    /// box's place). Removed coordinates get decoupled unit rows.
    fn mass(&self, open: bool, seat: Seat, n: u32) -> Mat {
        let (mb, mg, jg, phi) = (
            self.cycle.bolt.mass_kg,
            self.cycle.round.projectile_kg,
            self.geometry.grenade_spin_kg_m2,
            self.cycle.round.phi,
        );
        let (gb, gg, e, rot, kappa) = (
            &self.g_bolt,
            &self.g_grenade,
            &self.axis,
            &self.rot,
            self.kappa,
        );
        let mut m = Mat::zeros();
        let mut qq = self.mount.mass_matrix()
            + mb * gb.transpose() * gb
            + f64::from(n) * mg * self.g_box.transpose() * self.g_box;
        if seat != Seat::Gone {
            qq += mg * gg.transpose() * gg + jg * rot * rot.transpose();
        }
        m.fixed_view_mut::<6, 6>(0, 0).copy_from(&qq);
        let qx = -mb * gb.transpose() * e;
        m.fixed_view_mut::<6, 1>(0, X).copy_from(&qx);
        m.fixed_view_mut::<1, 6>(X, 0).copy_from(&qx.transpose());
        m[(X, X)] = mb;
        if seat != Seat::Gone {
            let ql = mg * gg.transpose() * e + jg * kappa * rot;
            m.fixed_view_mut::<6, 1>(0, L).copy_from(&ql);
            m.fixed_view_mut::<1, 6>(L, 0).copy_from(&ql.transpose());
            m[(L, L)] = phi * mg + jg * kappa * kappa;
        }
        let mut removed = [false; N];
        if self.fixed_body {
            removed[..6].fill(true);
        }
        removed[X] = !open;
        removed[L] = seat != Seat::Moving;
        for i in (0..N).filter(|&i| removed[i]) {
            for j in 0..N {
                m[(i, j)] = 0.0;
                m[(j, i)] = 0.0;
            }
            m[(i, i)] = 1.0;
        }
        m
    }

    /// The gun loaded: bolt closed, a round chambered, the rest of the box's
    /// `box_rounds` in the box, at rest.
    pub fn loaded(&self) -> GunState {
        GunState {
            cycle: CycleState {
                closed: true,
                closed_s: f64::INFINITY,
                ..CycleState::default()
            },
            seat: Seat::Seated,
            in_box: self.geometry.box_rounds.saturating_sub(1),
            ..GunState::default()
        }
    }

    /// The bolt slides: not closed, and not locked by a stoppage.
    fn bolt_free(c: &CycleState) -> bool {
        !c.closed && (!c.jammed || c.gas_on)
    }

    fn minv(&self, s: &GunState) -> &Mat {
        let n = (s.in_box as usize).min(self.minv.len() - 1);
        &self.minv[n][usize::from(Self::bolt_free(&s.cycle))][seat_index(s.seat)]
    }

    fn velocities(s: &GunState) -> Vec8 {
        let mut v = Vec8::zeros();
        v.fixed_rows_mut::<6>(0)
            .copy_from(&Vector6::from(s.mount.qd));
        v[X] = s.cycle.xd;
        v[L] = s.cycle.gas.v;
        v
    }

    fn rates(&self, s: &GunState) -> Rates {
        let c = &s.cycle;
        // Gravity along the barrel (rearwards positive).
        let g = self.g_along;
        let mut f = Vec8::zeros();
        if !self.fixed_body {
            // The feet and the gunner, and the weight gone since loading.
            let gone = self
                .geometry
                .box_rounds
                .saturating_sub(1)
                .saturating_sub(s.in_box);
            let mut q = self.mount.forces(&s.mount) + self.lift_box * f64::from(gone);
            if s.seat == Seat::Gone {
                q += self.lift_grenade;
            }
            f.fixed_rows_mut::<6>(0).copy_from(&q);
        }
        if Self::bolt_free(c) {
            // Spring, buffer, feed, friction and the gas (the inertial term
            // is the mass matrix's): rearwards positive.
            f[X] = self.cycle.bolt_force(c, 0.0) + self.cycle.bolt.mass_kg * g;
        }
        let gas = if c.gas_on {
            self.cycle.round.rates(&c.gas, c.x, c.xd, 0.0)
        } else {
            Default::default()
        };
        if s.seat == Seat::Moving {
            f[L] = c.gas.p * self.cycle.round.bore_area_m2 - self.cycle.round.projectile_kg * g;
        }
        if !self.fixed_body && c.gas_on && s.seat == Seat::Gone {
            // After the exit the gas leaves through the muzzle: the body
            // is pushed back by p S (the jet), the bolt by p S_b, the
            // chamber's shoulders forward by p (S_b − S).
            let q = self.thrust * c.gas.p;
            for i in 0..6 {
                f[i] += q[i];
            }
        }
        let mut qdd = self.minv(s) * f;
        // At a stop, pressed into it, the bolt rides with the body: the
        // configuration with the bolt locked (its forces internal).
        let pressed = (c.x <= 0.0 && c.xd <= 0.0 && qdd[X] < 0.0)
            || (c.x >= self.cycle.bolt.stroke_m && c.xd >= 0.0 && qdd[X] > 0.0);
        if Self::bolt_free(c) && pressed {
            let n = (s.in_box as usize).min(self.minv.len() - 1);
            let mut fl = f;
            fl[X] = 0.0;
            qdd = self.minv[n][0][seat_index(s.seat)] * fl;
            qdd[X] = 0.0;
        }
        Rates {
            qd: Self::velocities(s),
            qdd,
            z: gas.z,
            gas_kg: gas.gas_kg,
            p: gas.p,
        }
    }

    fn advanced(s: &GunState, r: &Rates, h: f64) -> GunState {
        let mut n = *s;
        for i in 0..6 {
            n.mount.q[i] += h * r.qd[i];
            n.mount.qd[i] += h * r.qdd[i];
        }
        n.cycle.x += h * r.qd[X];
        n.cycle.xd += h * r.qdd[X];
        n.cycle.gas.l += h * r.qd[L];
        n.cycle.gas.v += h * r.qdd[L];
        if s.cycle.gas_on {
            n.cycle.gas.z = s.cycle.gas.z + h * r.z;
            n.cycle.gas.gas_kg = (s.cycle.gas.gas_kg + h * r.gas_kg).max(0.0);
            n.cycle.gas.p = (s.cycle.gas.p + h * r.p).max(0.0);
        }
        n.cycle.t += h;
        n
    }

    fn rk4(&self, s: &GunState, h: f64) -> GunState {
        let k1 = self.rates(s);
        let k2 = self.rates(&Self::advanced(s, &k1, h / 2.0));
        let k3 = self.rates(&Self::advanced(s, &k2, h / 2.0));
        let k4 = self.rates(&Self::advanced(s, &k3, h));
        let r = Rates {
            qd: (k1.qd + 2.0 * k2.qd + 2.0 * k3.qd + k4.qd) / 6.0,
            qdd: (k1.qdd + 2.0 * k2.qdd + 2.0 * k3.qdd + k4.qdd) / 6.0,
            z: (k1.z + 2.0 * k2.z + 2.0 * k3.z + k4.z) / 6.0,
            gas_kg: (k1.gas_kg + 2.0 * k2.gas_kg + 2.0 * k3.gas_kg + k4.gas_kg) / 6.0,
            p: (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p) / 6.0,
        };
        Self::advanced(s, &r, h)
    }

    /// An impact on the bolt: `ẋ⁺ = −e ẋ⁻`, the body taking the blow.
    fn impact(&self, s: &mut GunState, restitution: f64) {
        self.impulse(s, X, restitution);
    }

    /// An impact on coordinate `k` (the bolt `X` or the grenade `L`) with
    /// restitution: its velocity reversed times `e`, the body taking the
    /// blow through `M⁻¹` (momentum kept).
    fn impulse(&self, s: &mut GunState, k: usize, restitution: f64) {
        let minv = *self.minv(s);
        let v = Self::velocities(s)[k];
        let lambda = -(1.0 + restitution) * v / minv[(k, k)];
        let dv = minv.column(k) * lambda;
        for i in 0..6 {
            s.mount.qd[i] += dv[i];
        }
        if Self::bolt_free(&s.cycle) {
            s.cycle.xd += dv[X];
        }
        if s.seat == Seat::Moving {
            s.cycle.gas.v += dv[L];
        }
    }

    /// A named failure: the grenade (if moving) and the bolt brought to
    /// rest against the body by plastic impulses (momentum kept), the gas
    /// ended, the automatic jammed.
    fn jam(&self, s: &mut GunState) {
        if s.seat == Seat::Moving {
            self.impulse(s, L, 0.0);
            s.cycle.gas.v = 0.0;
        }
        if Self::bolt_free(&s.cycle) {
            self.impulse(s, X, 0.0);
            s.cycle.xd = 0.0;
        }
        s.cycle.gas_on = false;
        s.cycle.gas.moving = false;
        s.seat = Seat::Seated;
        s.cycle.jammed = true;
    }

    /// Advances `s` by one sub-step `h`, landing on every event inside it;
    /// `fire` ignites the next round once the bolt has been closed for the
    /// firing delay (if a round is seated). Returns the events (bits of
    /// [`event`]).
    pub fn step(&self, s: &mut GunState, h: f64, fire: bool) -> u32 {
        let (mut events, mut left) = (0, h);
        for _ in 0..16 {
            if left <= 0.0 {
                break;
            }
            let (e, used) = self.advance(s, left, fire);
            events |= e;
            left -= used;
        }
        events
    }

    /// [`Gun::step`] that stops early, just after an ignition, the
    /// pressure's peak or a muzzle exit (so that the caller can change its
    /// sub-step for the shot and see the gun at the peak and as the grenade
    /// leaves): returns the events and the time
    /// advanced (`h` unless it stopped early), s.
    pub fn advance(&self, s: &mut GunState, h: f64, fire: bool) -> (u32, f64) {
        let bolt = &self.cycle.bolt;
        let mut events = 0;
        let mut left = h;
        for _ in 0..16 {
            if events & (event::IGNITION | event::MUZZLE_EXIT | event::PEAK) != 0 {
                break;
            }
            if left <= 0.0 {
                break;
            }
            if s.cycle.closed {
                let wait = if fire && !s.cycle.gas_on && !s.cycle.jammed && s.seat == Seat::Seated {
                    (bolt.firing_delay_s - s.cycle.closed_s).max(0.0)
                } else {
                    f64::INFINITY
                };
                let dt = wait.min(left);
                // The closed gun still moves on its tripod.
                *s = self.rk4(s, dt);
                s.cycle.closed_s += dt;
                left -= dt;
                if wait > dt || wait.is_infinite() {
                    break;
                }
                s.cycle.gas = self.cycle.round.ignition(self.cycle.ignition_pa);
                s.cycle.gas_on = true;
                s.cycle.closed = false;
                s.cycle.ignited_at = s.cycle.t;
                s.cycle.travel_m = 0.0;
                s.cycle.returning = false;
                events |= event::IGNITION;
                continue;
            }
            let before = self.cycle.guards(&s.cycle);
            let trial = self.rk4(s, left);
            let crossed = |a: &[f64; GUARDS], b: &[f64; GUARDS]| {
                (0..GUARDS).find(|&i| a[i] < 0.0 && b[i] >= 0.0)
            };
            let g_trial = self.cycle.guards(&trial.cycle);
            let Some(mut which) = crossed(&before, &g_trial) else {
                *s = trial;
                left = 0.0;
                break;
            };
            // The earliest crossing: Illinois (regula falsi, the stale end
            // halved) on the guard that crossed, restarted on any other
            // found crossed sooner, down to 10 fs (the guards are smooth in
            // time: 3-24 RK4s where bisection took 48). Looser brackets
            // (1 ps) left momentum errors of 1e-5 N·s at the closing impact
            // (the momentum test).
            let (mut lo, mut hi) = (0.0, left);
            let mut g_lo = before;
            let (mut f_lo, mut f_hi) = (before[which], g_trial[which]);
            let mut side = 0i8;
            let scale = before[which].abs().max(g_trial[which].abs());
            for _ in 0..64 {
                if hi - lo <= 1e-14f64.max(4.0 * f64::EPSILON * hi) {
                    break;
                }
                let mut t = hi - f_hi * (hi - lo) / (f_hi - f_lo);
                if !(t > lo && t < hi) {
                    t = 0.5 * (lo + hi);
                }
                let g = self.cycle.guards(&self.rk4(s, t).cycle);
                match crossed(&before, &g) {
                    Some(j) if j != which && g_lo[j] < 0.0 => {
                        which = j;
                        (hi, f_lo, f_hi, side) = (t, g_lo[j], g[j], 0);
                    }
                    Some(_) => {
                        (hi, f_hi) = (t, g[which]);
                        // Landed on the crossing's side within rounding of
                        // the guard's scale: done.
                        if f_hi <= 1e-13 * scale {
                            break;
                        }
                        if side == -1 {
                            f_lo *= 0.5;
                        }
                        side = -1;
                    }
                    None => {
                        (lo, f_lo, g_lo) = (t, g[which], g);
                        if side == 1 {
                            f_hi *= 0.5;
                        }
                        side = 1;
                    }
                }
            }
            let mut at = self.rk4(s, hi);
            let which = crossed(&before, &self.cycle.guards(&at.cycle)).unwrap_or(usize::MAX);
            left -= hi;
            match which {
                0 => {
                    at.cycle.gas.moving = true;
                    at.seat = Seat::Moving;
                    events |= event::SHOT_START;
                }
                1 => {
                    at.cycle.gas.z = 1.0;
                    at.cycle.gas.burnt = true;
                    events |= event::BURNOUT;
                    if !at.cycle.gas.moving {
                        // Burnt out below the shot-start pressure: the
                        // grenade will not move.
                        self.jam(&mut at);
                        events |= event::GRENADE_STUCK;
                    }
                }
                2 => {
                    at.cycle.gas.exited = true;
                    at.cycle.gas.l = self.cycle.round.travel_m;
                    at.seat = Seat::Gone;
                    events |= event::MUZZLE_EXIT;
                }
                3 => {
                    at.cycle.gas_on = false;
                    events |= event::GAS_END;
                }
                4 => {
                    at.cycle.x = bolt.stroke_m;
                    at.cycle.log.rear = (at.cycle.t, at.cycle.xd.abs());
                    self.impact(&mut at, bolt.rear_restitution);
                    at.cycle.returning = true;
                    events |= event::REAR_STOP;
                    events |= self.turned(&mut at);
                }
                5 => {
                    at.cycle.x = 0.0;
                    let closing = (at.cycle.t, at.cycle.xd.abs());
                    self.impact(&mut at, bolt.front_restitution);
                    if at.cycle.xd.abs() < bolt.closed_speed_m_s {
                        // Plastic: the bolt joins the body (its remaining
                        // relative speed taken out by the same impulse law).
                        self.impact(&mut at, 0.0);
                        at.cycle.xd = 0.0;
                        at.cycle.closed = true;
                        at.cycle.closed_s = 0.0;
                        at.cycle.gas = Default::default();
                        at.cycle.gas_on = false;
                        at.cycle.log.closed = closing;
                        at.cycle.log.cycle_s =
                            closing.0 - at.cycle.ignited_at + bolt.firing_delay_s;
                        events |= event::CLOSED;
                        if at.cycle.travel_m < bolt.feed_m.1 {
                            // A short recoil: the bolt did not travel past
                            // the feed, no round was fed; a stoppage.
                            at.cycle.jammed = true;
                            at.seat = Seat::Gone;
                            events |= event::SHORT_RECOIL;
                        } else {
                            self.chamber(&mut at);
                        }
                    } else {
                        // It rebounds: rearwards again, a recoil.
                        at.cycle.returning = false;
                    }
                }
                8 => {
                    // The recoil ended inside the stroke: the bolt turns.
                    at.cycle.xd = 0.0;
                    at.cycle.returning = true;
                    events |= self.turned(&mut at);
                }
                9 => {
                    // The grenade stopped in the bore.
                    self.jam(&mut at);
                    events |= event::GRENADE_STUCK;
                }
                10 => {
                    // The return stalled: the feed (and friction) hold it.
                    self.impact(&mut at, 0.0);
                    at.cycle.xd = 0.0;
                    at.cycle.jammed = true;
                    events |= event::STOPPAGE;
                }
                11 => {
                    // The breech opened before the grenade left: the gas
                    // vents through it, the case is torn from the chamber;
                    // a stoppage with the grenade stopped in the bore
                    // (`assumed:` by the torn case and the driving band).
                    self.jam(&mut at);
                    events |= event::GRENADE_STUCK;
                }
                12 => {
                    at.cycle.gas.peaked = true;
                    events |= event::PEAK;
                }
                // The returning bolt leaves the feed's segment: a round is
                // fed if the recoil went past the segment.
                7 if at.cycle.returning && at.cycle.travel_m >= bolt.feed_m.1 => {
                    at.cycle.log.fed = (at.cycle.t, at.cycle.xd.abs());
                    events |= event::FED;
                }
                // The feed's other crossings: only land on them.
                _ => {}
            }
            *s = at;
        }
        s.cycle.travel_m = s.cycle.travel_m.max(s.cycle.x);
        self.mount.reanchor(&mut s.mount);
        (events, h - left.max(0.0))
    }

    /// The body's 6×6 mass matrix with the bolt closed, the round seated
    /// and a full box (the gun at rest, for `modes`).
    pub fn closed_mass_matrix(&self) -> nalgebra::Matrix6<f64> {
        self.mass(
            false,
            Seat::Seated,
            self.geometry.box_rounds.saturating_sub(1),
        )
        .fixed_view::<6, 6>(0, 0)
        .into_owned()
    }

    /// The parameters of the automatic.
    pub fn cycle(&self) -> &CycleParams {
        &self.cycle
    }

    /// The mount.
    pub fn mount(&self) -> &Mount {
        &self.mount
    }

    /// The geometry.
    pub fn geometry(&self) -> &GunGeometry {
        &self.geometry
    }

    /// The closing bolt chambers the box's next round, if any: the round
    /// moves from the box to the chamber inside the body, the generalised
    /// momentum `M Q̇` kept.
    fn chamber(&self, s: &mut GunState) {
        if s.in_box == 0 {
            s.seat = Seat::Gone;
            return;
        }
        let p = self.mass(false, Seat::Gone, s.in_box) * Self::velocities(s);
        s.in_box -= 1;
        s.seat = Seat::Seated;
        let v = self.minv(s) * p;
        for i in 0..6 {
            s.mount.qd[i] = v[i];
        }
    }

    /// A bolt that has just turned (at rest after its recoil, or after a
    /// dead rear-stop impact) with the gas gone starts its return only if
    /// the spring beats the feed and the friction; otherwise it is a
    /// stoppage and the bolt stays where it is.
    fn turned(&self, s: &mut GunState) -> u32 {
        let c = &s.cycle;
        let along = self.mount.params().gravity_m_per_s2 * self.geometry.elevation_rad.sin();
        if c.gas_on || c.xd.abs() > 0.0 || self.cycle.can_return(c.x, along) {
            return 0;
        }
        s.cycle.jammed = true;
        event::STOPPAGE
    }

    /// The system's momentum along the barrel axis (body, bolt, the
    /// chambered grenade and the box's rounds), N·s — conserved by the
    /// automatic's internal forces.
    pub fn axial_momentum(&self, s: &GunState) -> f64 {
        let m = self.mount.mass_matrix();
        let qd = Vector6::from(s.mount.qd);
        let body = (m * qd).fixed_rows::<3>(0).dot(&self.axis);
        let gb = Mount::point_jacobian(&self.geometry.bolt_at_m);
        let vb = gb * qd - self.axis * s.cycle.xd;
        let mut p = body + self.cycle.bolt.mass_kg * vb.dot(&self.axis);
        let in_box = f64::from(s.in_box) * self.cycle.round.projectile_kg;
        p += in_box * (self.g_box * qd).dot(&self.axis);
        if s.seat != Seat::Gone {
            let gg = Mount::point_jacobian(&self.geometry.grenade_at_m);
            let vg = gg * qd
                + self.axis
                    * if s.seat == Seat::Moving {
                        s.cycle.gas.v
                    } else {
                        0.0
                    };
            p += self.cycle.round.projectile_kg * vg.dot(&self.axis);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::super::cycle::event;
    use super::super::cycle::fixtures::params as cycle_params;
    use super::super::mount::fixtures::params as mount_params;
    use super::super::mount::{Contact, Mount};
    use super::*;

    fn geometry(elevation_rad: f64) -> GunGeometry {
        GunGeometry {
            elevation_rad,
            bolt_at_m: [-0.15, 0.0, 0.08],
            grenade_at_m: [0.05, 0.0, 0.08],
            grenade_spin_kg_m2: 3.0e-5,
            twist_m: 1.2,
            box_at_m: [0.0, 0.15, -0.02],
            box_rounds: 10,
        }
    }

    fn gun(contact: Contact, elevation_rad: f64, fixed: bool) -> Gun {
        let mount = Mount::new(mount_params(contact)).expect("mount");
        Gun::new(mount, cycle_params(), geometry(elevation_rad), fixed)
    }

    /// (ignition times, (peak pressure, muzzle velocity) per round, the
    /// largest |pitch| and the end state).
    fn burst(
        g: &Gun,
        rounds: usize,
        seconds: f64,
        h: f64,
    ) -> (Vec<f64>, Vec<(f64, f64)>, f64, GunState) {
        let mut s = g.loaded();
        let (mut ign, mut shots) = (Vec::new(), Vec::new());
        let (mut peak, mut vm, mut pitch) = (0.0f64, 0.0, 0.0f64);
        for _ in 0..(seconds / h).round() as usize {
            let e = g.step(&mut s, h, ign.len() < rounds);
            if e & event::IGNITION != 0 {
                if !ign.is_empty() {
                    shots.push((peak, vm));
                }
                ign.push(s.cycle.ignited_at);
                peak = 0.0;
            }
            if s.cycle.gas_on {
                peak = peak.max(s.cycle.gas.p);
            }
            if e & event::MUZZLE_EXIT != 0 {
                vm = s.cycle.gas.v;
            }
            pitch = pitch.max(s.mount.q[4].abs());
        }
        if !ign.is_empty() {
            shots.push((peak, vm));
        }
        (ign, shots, pitch, s)
    }

    fn clamped(cp: CycleParams) -> Gun {
        let mount = Mount::new(mount_params(Contact::Bilateral)).expect("mount");
        Gun::new(mount, cp, geometry(0.0), true)
    }

    #[test]
    fn a_single_shot_cycles_the_bolt_once_and_it_closes_again() {
        let (ign, shots, pitch, s) = burst(&clamped(cycle_params()), 1, 0.5, 2e-6);
        assert_eq!(ign.len(), 1);
        let (peak, v) = shots[0];
        assert!(peak > 20e6 && v > 80.0, "{peak} Pa, {v} m/s");
        assert!(
            s.cycle.closed && s.cycle.x == 0.0 && !s.cycle.gas_on,
            "{s:?}"
        );
        assert_eq!(pitch, 0.0, "clamped");
    }

    #[test]
    fn with_the_trigger_held_the_rate_of_fire_comes_out_of_the_bolt() {
        let p = cycle_params();
        let (ign, shots, _, _) = burst(&clamped(p), 4, 1.0, 2e-6);
        assert_eq!((ign.len(), shots.len()), (4, 4), "{ign:?}");
        let cycles: Vec<f64> = ign.windows(2).map(|w| w[1] - w[0]).collect();
        for c in &cycles {
            assert!((c - cycles[0]).abs() < 1e-4, "{cycles:?}");
            assert!(*c > 0.02 && *c < 0.5, "{c} s");
        }
        // A stiffer spring returns the bolt sooner.
        let mut stiffer = p;
        stiffer.bolt.spring_rate_n_per_m *= 2.0;
        let (ign2, _, _, _) = burst(&clamped(stiffer), 2, 1.0, 2e-6);
        assert!(
            ign2[1] - ign2[0] < cycles[0],
            "{} vs {}",
            ign2[1] - ign2[0],
            cycles[0]
        );
        // This buffer stops the bolt short of the rear stop; with four
        // times the flow area (a sixteenth of the force) it strikes it.
        let strikes = |cp: CycleParams| {
            let g = clamped(cp);
            let mut s = g.loaded();
            (0..200_000).fold(0, |n, k| {
                n + usize::from(g.step(&mut s, 2e-6, k == 0) & event::REAR_STOP != 0)
            })
        };
        assert_eq!(strikes(p), 0);
        let mut weak = p;
        weak.buffer.area_scale = 4.0;
        assert!(strikes(weak) >= 1);
    }

    #[test]
    fn a_long_burst_ends_when_the_box_is_empty() {
        let g = gun(Contact::Unilateral, 0.2, false);
        let (ign, _, _, end) = burst(&g, 50, 1.5, 4e-6);
        assert_eq!(
            ign.len(),
            10,
            "the box's rounds, the chambered one included"
        );
        assert_eq!((end.in_box, end.seat), (0, Seat::Gone));
        assert!(end.cycle.closed);
    }

    #[test]
    fn without_the_trigger_the_bolt_stays_closed() {
        let (ign, _, _, s) = burst(&clamped(cycle_params()), 0, 0.05, 2e-6);
        assert!(ign.is_empty() && s.cycle.closed && s.cycle.x == 0.0 && !s.cycle.gas_on);
    }

    #[test]
    fn sub_steps_converge_on_pressure_velocity_and_cycle() {
        for g in [clamped(cycle_params()), gun(Contact::Bilateral, 0.2, false)] {
            let (a, sa, _, _) = burst(&g, 2, 0.6, 4e-6);
            let (b, sb, _, _) = burst(&g, 2, 0.6, 5e-7);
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

    #[test]
    fn a_grenade_that_cannot_leave_and_a_bolt_that_cannot_return_are_named_events() {
        // A shot-start pressure the charge never reaches: it burns out
        // with the grenade seated. (Moving, a grenade stops in this bore
        // only by gravity: the lumped model has no bore resistance.)
        let mut weak = cycle_params();
        weak.round.shot_start_pa = 2.0e9;
        let g = clamped(weak);
        let mut s = g.loaded();
        let mut seen = 0;
        for k in 0..50_000 {
            seen |= g.step(&mut s, 2e-6, k < 10);
        }
        assert!(seen & event::GRENADE_STUCK != 0, "{seen:b}");
        assert!(seen & event::MUZZLE_EXIT == 0 && s.cycle.jammed);
        // A feed the spring cannot overcome: the return stroke stalls.
        let mut stiff = cycle_params();
        stiff.bolt.feed_n = 1.0e4;
        let g = clamped(stiff);
        let mut s = g.loaded();
        let mut seen = 0;
        for _ in 0..200_000 {
            seen |= g.step(&mut s, 2e-6, true);
        }
        assert!(
            seen & event::STOPPAGE != 0 && seen & event::CLOSED == 0,
            "{seen:b}"
        );
        assert!(s.cycle.jammed && s.cycle.x > 0.0);
    }

    #[test]
    fn the_automatics_forces_are_internal_axial_momentum_is_conserved() {
        // No axial force from the ground or the gunner: level barrel, feet
        // and gunner without x stiffness or damping; the only external
        // axial force is the muzzle jet's after the exit.
        let mut mp = mount_params(Contact::Bilateral);
        for f in &mut mp.feet {
            f.stiffness_n_per_m[0] = 0.0;
            f.damping_n_s_per_m[0] = 0.0;
        }
        mp.gunner.stiffness_n_per_m[0] = 0.0;
        mp.gunner.damping_n_s_per_m[0] = 0.0;
        let mut cp = cycle_params();
        cp.buffer.area_scale = 4.0; // the bolt strikes the rear stop too
        let g = Gun::new(Mount::new(mp).expect("mount"), cp, geometry(0.0), false);
        let mut s = g.loaded();
        let mut before = g.axial_momentum(&s);
        let (mut worst, mut seen, mut lost, mut jet) = (0.0f64, 0u32, 0.0, 0.0);
        let area = cp.round.bore_area_m2;
        // The muzzle jet's pressure on the body after the exit, Pa.
        let jet_pa = |s: &GunState| {
            if s.cycle.gas_on && s.seat == Seat::Gone {
                s.cycle.gas.p
            } else {
                0.0
            }
        };
        for k in 0..100_000 {
            let p0 = jet_pa(&s);
            let e = g.step(&mut s, 2e-6, k == 0);
            seen |= e;
            let now = g.axial_momentum(&s);
            if e & event::MUZZLE_EXIT != 0 {
                // The grenade takes its momentum with it (its absolute
                // velocity: relative plus the barrel's).
                lost = before - now;
            } else {
                // After the exit the jet pushes the gun back by p S.
                let thrust = -0.5 * (p0 + jet_pa(&s)) * area * 2e-6;
                jet += thrust;
                worst = worst.max((now - before - thrust).abs());
            }
            before = now;
        }
        // The after-effect: a few N·s, a few per cent of the grenade's.
        assert!(jet < -0.5 && jet > -0.15 * lost, "the jet {jet} N·s");
        assert!(
            seen & event::REAR_STOP != 0 && seen & event::CLOSED != 0,
            "{seen:b}"
        );
        assert!(lost > 50.0 && lost < 80.0, "the grenade carried {lost} N·s");
        // Per sub-step (impacts and the next round's chambering included)
        // the momentum moves by the jet's impulse (the trapezoid's error
        // where the after-effect ends inside a step) and rounding.
        assert!(worst < 1e-5 * lost, "{worst}");
    }

    #[test]
    fn on_the_tripod_the_burst_moves_the_gun_and_it_settles_after() {
        let g = gun(Contact::Bilateral, 0.2, false);
        let (ign, shots, pitch, end) = burst(&g, 3, 1.5, 2e-6);
        assert_eq!(ign.len(), 3);
        assert!(pitch > 1e-4, "the barrel bounces: {pitch} rad");
        assert!(shots.iter().all(|s| s.1 > 80.0));
        // A second after the last round the gun is near rest again.
        let v: f64 = end.mount.qd.iter().map(|v| v.abs()).sum();
        assert!(v < 1e-2, "{:?}", end.mount.qd);
        // The clamped gun's rate of fire differs from the one on the tripod
        // (the body's recoil changes the bolt's relative motion).
        let (ign_c, _, _, _) = burst(&gun(Contact::Bilateral, 0.2, true), 2, 0.5, 2e-6);
        assert!((ign[1] - ign[0] - (ign_c[1] - ign_c[0])).abs() > 1e-5);
    }
}
