//! The WW-4 as one system: the launcher of [`super::launcher`], the mounts'
//! servos of [`super::isolation`], the carrier's motion of
//! [`super::carrier`] and the pack's rockets of [`super::rocket`], advanced
//! by RK4 sub-steps that end on the motor's corners (the thrust's rise,
//! burnout) and on located events: the detent's release, the exit, a
//! rocket that stops on the guide. Allocation-free after construction.
//!
//! One rocket moves at a time: the others sit in their tubes as part of
//! the guide's rigid body (the pack), each at the rockets' rest place
//! along the guide and its tube's offset across it. A rocket ignited is
//! held by the detent (rigid with the guide, its thrust acting through the
//! detent), released when the thrust beats the detent and its weight's
//! share, and removed from the system as it leaves (the launcher's
//! velocities continuous, its accelerations jump).

use super::carrier::CarrierInput;
use super::isolation::{Gains, IsolationMode, Measured, Servo, ServoParams};
use super::launcher::{A, B, Base, GuideBody, Launcher, LauncherParams, PHI, Rider, Vec5, XI, Y};
use super::rocket::RocketParams;

/// The most tubes a pack has.
pub const MAX_TUBES: usize = 8;

/// Events of a sub-step (bits).
pub mod event {
    /// A detent let its rocket go.
    pub const RELEASE: u32 = 1;
    /// A rocket left the guide.
    pub const EXIT: u32 = 2;
    /// A rocket will not leave the guide (burnt out held, or stopped on it).
    pub const STUCK: u32 = 4;
    /// The front mount struck its end stop.
    pub const STOP_FRONT: u32 = 8;
    /// The rear mount struck its end stop.
    pub const STOP_REAR: u32 = 16;
}

/// The whole system's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Ww4Params {
    /// The launcher.
    pub launcher: LauncherParams,
    /// The rocket (all alike).
    pub rocket: RocketParams,
    /// The servos (both alike).
    pub servo: ServoParams,
    /// Each mount's gains (front, rear).
    pub gains: [Gains; 2],
    /// The mounts' mode at the start.
    pub mode: IsolationMode,
    /// The carrier's motion.
    pub carrier: CarrierInput,
    /// The mounts' places ahead of the carrier's centre of mass, m.
    pub mounts_on_carrier_m: [f64; 2],
    /// The carrier's motion fades in over this long from rest, s (a
    /// launcher at rest on a carrier already moving would start with a
    /// jolt).
    pub carrier_fade_s: f64,
    /// The rockets' centre of mass at rest, from the pivot along the
    /// guide, m.
    pub rest_along_m: f64,
    /// The tubes' offsets across the guide, in firing order, m.
    pub tubes_across_m: [f64; MAX_TUBES],
    /// How many tubes.
    pub tubes: usize,
}

/// The rocket in progress.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Active {
    /// Its tube, from 0.
    pub tube: usize,
    /// Ignition time, s.
    pub ignited_at_s: f64,
    /// Let go by the detent.
    pub released: bool,
    /// It will not leave (held at burnout, or stopped on the guide).
    pub stuck: bool,
}

/// The system's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SysState {
    /// Coordinates (`ξ`, `φ` meaningful while a rocket is active).
    pub q: Vec5,
    /// Their rates.
    pub qd: Vec5,
    /// The servos' strokes, m.
    pub u: [f64; 2],
    /// Time, s.
    pub t: f64,
    /// The mounts' mode.
    pub mode: IsolationMode,
    /// The gains in force.
    pub gains: [Gains; 2],
    /// Tubes still loaded (bit per tube; the active one's bit stays set
    /// until it leaves).
    pub loaded: u32,
    /// The rocket in progress.
    pub active: Option<Active>,
}

/// A rocket as it leaves the guide.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Exit {
    /// Its tube, from 0.
    pub tube: usize,
    /// Time, s.
    pub t_s: f64,
    /// From ignition, s.
    pub time_on_guide_s: f64,
    /// Its speed along the guide relative to it, m/s.
    pub relative_speed_m_s: f64,
    /// The guide's elevation, rad (absolute: laid plus its motion).
    pub elevation_rad: f64,
    /// The guide's pitch rate, rad/s (the rocket's at exit).
    pub pitch_rate_rad_s: f64,
    /// The rocket's velocity in the earth frame (X forward, Y up), m/s.
    pub velocity_m_s: [f64; 2],
    /// Its centre of mass from the platform's rest centre, m.
    pub position_m: [f64; 2],
    /// Its spin, rad/s.
    pub spin_rad_s: f64,
}

/// The system's equations.
#[derive(Clone, Debug)]
pub struct System {
    p: Ww4Params,
    launcher: Launcher,
    servos: [Servo; 2],
    roll_arm_m: f64,
    /// The full pack (every tube loaded) as the guide's body.
    bare: GuideBody,
}

/// Rates of the state.
#[derive(Clone, Copy)]
struct Rates {
    qd: Vec5,
    qdd: Vec5,
    ud: [f64; 2],
}

/// The rocket's three guards (release, exit, stopped) and one per mount
/// (its end stop met or left).
const GUARDS: usize = 5;

impl System {
    /// The system at rest with every tube loaded; `Err` names what cannot
    /// stand.
    pub fn new(p: Ww4Params) -> Result<Self, String> {
        if p.tubes == 0 || p.tubes > MAX_TUBES {
            return Err(format!("{} tubes: 1 to {MAX_TUBES}", p.tubes));
        }
        let l = &p.launcher;
        let bare = GuideBody {
            mass_kg: l.guide_kg,
            cg_m: l.guide_cg_m,
            inertia_kg_m2: l.guide_inertia_kg_m2,
        };
        let mut s = Self {
            launcher: Launcher::new(*l, &bare, None)?,
            servos: std::array::from_fn(|i| Servo {
                params: p.servo,
                gains: p.gains[i],
            }),
            roll_arm_m: p.rocket.roll_arm_m(),
            bare,
            p,
        };
        let full = s.guide(u32::MAX, None);
        s.launcher = Launcher::new(s.p.launcher, &full, None)?;
        Ok(s)
    }

    /// The parameters.
    pub fn params(&self) -> &Ww4Params {
        &self.p
    }

    /// The launcher's equations.
    pub fn launcher(&self) -> &Launcher {
        &self.launcher
    }

    /// At rest, every tube loaded, the profile's mode and gains.
    pub fn at_rest(&self) -> SysState {
        SysState {
            q: Vec5::zeros(),
            qd: Vec5::zeros(),
            u: [0.0; 2],
            t: 0.0,
            mode: self.p.mode,
            gains: self.p.gains,
            loaded: (1u32 << self.p.tubes) - 1,
            active: None,
        }
    }

    /// The guide with the loaded rockets of `loaded` but `except`.
    fn guide(&self, loaded: u32, except: Option<usize>) -> GuideBody {
        let r = &self.p.rocket;
        let it = r.mass_kg * r.length_m * r.length_m / 12.0;
        (0..self.p.tubes)
            .filter(|&k| loaded & (1 << k) != 0 && Some(k) != except)
            .fold(self.bare, |g, k| {
                g.with(
                    r.mass_kg,
                    [self.p.rest_along_m, self.p.tubes_across_m[k]],
                    it,
                )
            })
    }

    fn rider(&self, s: &SysState) -> Option<Rider> {
        s.active.map(|a| Rider {
            held: !a.released || a.stuck,
            ..self.p.rocket.rider(
                s.t - a.ignited_at_s,
                self.p.tubes_across_m[a.tube],
                self.roll_arm_m,
            )
        })
    }

    /// The carrier's and the platform's displacements at mount `i`.
    fn measured(
        &self,
        s: &SysState,
        i: usize,
        c: &super::carrier::CarrierMotion,
        (sa, ca): (f64, f64),
    ) -> Measured {
        let (y0, yd0) = c.at(self.p.mounts_on_carrier_m[i]);
        let (w, wd) = super::carrier::fade(s.t, self.p.carrier_fade_s);
        let (yc, ycd) = (w * y0, wd * y0 + w * yd0);
        let x = self.p.launcher.mounts[i].x_m;
        Measured {
            carrier_m: yc,
            carrier_rate_m_s: ycd,
            platform_m: s.q[Y] + x * sa,
            platform_rate_m_s: s.qd[Y] + x * ca * s.qd[A],
        }
    }

    /// The mounts' lower ends and the servos' strokes with their rates.
    pub fn base(&self, s: &SysState) -> (Base, [(f64, f64); 2]) {
        let mut b = Base::default();
        let mut strokes = [(0.0, 0.0); 2];
        let c = self.p.carrier.motion(s.t);
        let sc = s.q[A].sin_cos();
        for (i, servo) in self.servos.iter().enumerate() {
            let m = self.measured(s, i, &c, sc);
            let servo = Servo {
                gains: s.gains[i],
                ..*servo
            };
            let (u, ud) = servo.stroke(s.mode, s.u[i], &m);
            b.s_m[i] = m.carrier_m + u;
            b.rate_m_s[i] = m.carrier_rate_m_s + ud;
            strokes[i] = (u, ud);
        }
        (b, strokes)
    }

    fn rates(&self, s: &SysState) -> Rates {
        self.rates_with(s, &self.guide(s.loaded, s.active.map(|a| a.tube)))
    }

    /// [`Self::rates`] with the guide's body given (it changes only when a
    /// rocket starts or leaves: once per RK4 step, not per stage).
    fn rates_with(&self, s: &SysState, guide: &GuideBody) -> Rates {
        let guide = *guide;
        let rider = self.rider(s);
        let (base, strokes) = self.base(s);
        let qdd = self
            .launcher
            .accelerations(&s.q, &s.qd, &guide, rider.as_ref(), &base)
            .unwrap_or_default();
        Rates {
            qd: s.qd,
            qdd,
            ud: [strokes[0].1, strokes[1].1],
        }
    }

    /// The launcher's mass matrix at rest with the pack full.
    pub fn rest_mass_matrix(&self) -> super::launcher::Mat5 {
        let g = self.guide(u32::MAX, None);
        self.launcher.mass_matrix(&Vec5::zeros(), &g, None)
    }

    /// The state's rates: `q̇`, `q̈` and the strokes' rates (for the
    /// stability check's linearisation).
    pub fn state_rates(&self, s: &SysState) -> (Vec5, Vec5, [f64; 2]) {
        let r = self.rates(s);
        (r.qd, r.qdd, r.ud)
    }

    fn advanced(s: &SysState, r: &Rates, h: f64) -> SysState {
        let mut n = *s;
        n.q += r.qd * h;
        n.qd += r.qdd * h;
        n.u[0] += r.ud[0] * h;
        n.u[1] += r.ud[1] * h;
        n.t += h;
        n
    }

    fn rk4(&self, s: &SysState, h: f64) -> SysState {
        let g = self.guide(s.loaded, s.active.map(|a| a.tube));
        let k1 = self.rates_with(s, &g);
        let k2 = self.rates_with(&Self::advanced(s, &k1, h / 2.0), &g);
        let k3 = self.rates_with(&Self::advanced(s, &k2, h / 2.0), &g);
        let k4 = self.rates_with(&Self::advanced(s, &k3, h), &g);
        let r = Rates {
            qd: (k1.qd + (k2.qd + k3.qd) * 2.0 + k4.qd) / 6.0,
            qdd: (k1.qdd + (k2.qdd + k3.qdd) * 2.0 + k4.qdd) / 6.0,
            ud: std::array::from_fn(|i| (k1.ud[i] + 2.0 * (k2.ud[i] + k3.ud[i]) + k4.ud[i]) / 6.0),
        };
        let mut n = Self::advanced(s, &r, h);
        // The ideal servo's stroke is the control law's (algebraic): the
        // state follows it, so that a fault freezes it where it was.
        if self.p.servo.time_constant_s <= 0.0 && n.mode != IsolationMode::OffFaulted {
            let (_, strokes) = self.base(&n);
            n.u = [strokes[0].0, strokes[1].0];
        }
        n
    }

    /// The absolute elevation of the guide.
    pub fn elevation_rad(&self, s: &SysState) -> f64 {
        self.p.launcher.elevation_rad + s.q[A] + s.q[B]
    }

    /// The mounts' deflections and their rates.
    pub fn deflections(&self, s: &SysState) -> [(f64, f64); 2] {
        let (b, _) = self.base(s);
        std::array::from_fn(|i| self.launcher.mount_deflection(i, &s.q, &s.qd, &b))
    }

    /// Which mounts are on their end stops.
    pub fn on_stops(&self, s: &SysState) -> [bool; 2] {
        let travel = self.p.launcher.stops.travel_m;
        self.deflections(s).map(|(d, _)| d.abs() > travel)
    }

    /// The located events' guards: each crosses from negative to zero at
    /// its event. The mounts' are oriented by `on_stop` at the sub-step's
    /// start (meeting the stop, or leaving it: both are kinks of the force,
    /// and RK4 keeps its order only if the step ends there).
    fn guards(&self, s: &SysState, on_stop: [bool; 2]) -> [f64; GUARDS] {
        let never = -1.0;
        let travel = self.p.launcher.stops.travel_m;
        let mut g = [never; GUARDS];
        if travel.is_finite() {
            for (i, (d, _)) in self.deflections(s).into_iter().enumerate() {
                // Scaled to metres-like magnitudes for the bracket's end test.
                g[3 + i] = if on_stop[i] {
                    travel - d.abs()
                } else {
                    d.abs() - travel
                };
            }
        }
        let Some(a) = s.active.filter(|a| !a.stuck) else {
            return g;
        };
        let r = &self.p.rocket;
        let t = s.t - a.ignited_at_s;
        if !a.released {
            let gr = self.p.launcher.gravity_m_per_s2;
            let push = r.thrust_n(t) - r.mass_at(t) * gr * self.elevation_rad(s).sin() - r.detent_n;
            g[0] = push / r.detent_n.max(1.0);
            return g;
        }
        g[1] = s.q[XI] - (self.p.rest_along_m + r.travel_m);
        g[2] = -s.qd[XI];
        g
    }

    /// The motor's corners ahead of `s` within `h`: the step ends there.
    fn corner(&self, s: &SysState, h: f64) -> f64 {
        let Some(a) = s.active else { return h };
        let r = &self.p.rocket;
        [r.rise_s, r.burn_time_s]
            .into_iter()
            .map(|c| a.ignited_at_s + c - s.t)
            .filter(|&d| d > 1e-12 && d < h)
            .fold(h, f64::min)
    }

    /// Ignites the next loaded tube; `false` if a rocket is in progress or
    /// none is left.
    pub fn ignite(&self, s: &mut SysState) -> bool {
        if s.active.is_some() {
            return false;
        }
        let Some(tube) = (0..self.p.tubes).find(|&k| s.loaded & (1 << k) != 0) else {
            return false;
        };
        s.active = Some(Active {
            tube,
            ignited_at_s: s.t,
            released: false,
            stuck: false,
        });
        s.q[XI] = self.p.rest_along_m;
        s.qd[XI] = 0.0;
        s.q[PHI] = 0.0;
        s.qd[PHI] = 0.0;
        true
    }

    /// The exit's record from the state at the exit.
    fn exit(&self, s: &SysState, a: &Active) -> Exit {
        let alpha = self.elevation_rad(s);
        let (sa, ca) = s.q[A].sin_cos();
        let o = self.p.launcher.pivot_m;
        let r_o = [ca * o[0] - sa * o[1], sa * o[0] + ca * o[1]];
        let e = [alpha.cos(), alpha.sin()];
        let n = [-e[1], e[0]];
        let (xi, eta) = (s.q[XI], self.p.tubes_across_m[a.tube]);
        let alphad = s.qd[A] + s.qd[B];
        let v: [f64; 2] = std::array::from_fn(|k| {
            let o_dot = [0.0, s.qd[Y]][k] + s.qd[A] * [-r_o[1], r_o[0]][k];
            o_dot + s.qd[XI] * e[k] + alphad * (xi * n[k] - eta * e[k])
        });
        Exit {
            tube: a.tube,
            t_s: s.t,
            time_on_guide_s: s.t - a.ignited_at_s,
            relative_speed_m_s: s.qd[XI],
            elevation_rad: alpha,
            pitch_rate_rad_s: alphad,
            velocity_m_s: v,
            position_m: std::array::from_fn(|k| [0.0, s.q[Y]][k] + r_o[k] + xi * e[k] + eta * n[k]),
            spin_rad_s: s.qd[PHI],
        }
    }

    /// Advances `s` by `h`, landing on every event; returns the events,
    /// the exit if a rocket left (one rocket moves at a time, so at most
    /// one), the time advanced (`h` unless 16 events fell in it: the
    /// caller steps on with the rest) and per mount the closing speed of
    /// the last strike on its end stop in the step (0: none), m/s.
    pub fn step(&self, s: &mut SysState, h: f64) -> (u32, Option<Exit>, f64, [f64; 2]) {
        let (mut events, mut exit) = (0, None);
        let mut strikes = [0.0; 2];
        let mut left = h;
        for _ in 0..16 {
            if left <= 1e-15 {
                break;
            }
            let dt = self.corner(s, left);
            let on_stop = self.on_stops(s);
            let before = self.guards(s, on_stop);
            let trial = self.rk4(s, dt);
            let after = self.guards(&trial, on_stop);
            let crossed = |a: &[f64; GUARDS], b: &[f64; GUARDS]| {
                (0..GUARDS).find(|&i| a[i] < 0.0 && b[i] >= 0.0)
            };
            let Some(which) = crossed(&before, &after) else {
                *s = trial;
                left -= dt;
                self.burnt_out_held(s, &mut events);
                continue;
            };
            // Illinois regula falsi on the guard that crossed, to 1 ps.
            let (mut lo, mut hi) = (0.0, dt);
            let (mut f_lo, mut f_hi) = (before[which], after[which]);
            let mut side = 0i8;
            for _ in 0..64 {
                if hi - lo <= 1e-12 {
                    break;
                }
                let mut t = hi - f_hi * (hi - lo) / (f_hi - f_lo);
                if !(t > lo && t < hi) {
                    t = 0.5 * (lo + hi);
                }
                let g = self.guards(&self.rk4(s, t), on_stop)[which];
                if g >= 0.0 {
                    (hi, f_hi) = (t, g);
                    if side == -1 {
                        f_lo *= 0.5;
                    }
                    side = -1;
                } else {
                    (lo, f_lo) = (t, g);
                    if side == 1 {
                        f_hi *= 0.5;
                    }
                    side = 1;
                }
            }
            let mut at = self.rk4(s, hi);
            left -= hi;
            if which >= 3 {
                // A mount met (or left) its stop: the rocket goes on.
                let i = which - 3;
                if !on_stop[i] {
                    events |= [event::STOP_FRONT, event::STOP_REAR][i];
                    strikes[i] = self.deflections(&at)[i].1.abs();
                }
                *s = at;
                continue;
            }
            let mut a = at.active.unwrap_or_default();
            match which {
                0 => {
                    a.released = true;
                    events |= event::RELEASE;
                }
                1 => {
                    exit = Some(self.exit(&at, &a));
                    at.loaded &= !(1 << a.tube);
                    at.active = None;
                    for k in [XI, PHI] {
                        at.q[k] = 0.0;
                        at.qd[k] = 0.0;
                    }
                    events |= event::EXIT;
                }
                _ => {
                    a.stuck = true;
                    at.qd[XI] = 0.0;
                    events |= event::STUCK;
                }
            }
            if at.active.is_some() {
                at.active = Some(a);
            }
            *s = at;
        }
        (events, exit, h - left.max(0.0), strikes)
    }

    /// A rocket still held at burnout will not leave: stuck.
    fn burnt_out_held(&self, s: &mut SysState, events: &mut u32) {
        if let Some(a) = s.active.as_mut()
            && !a.released
            && !a.stuck
            && s.t - a.ignited_at_s >= self.p.rocket.burn_time_s - 1e-12
        {
            a.stuck = true;
            *events |= event::STUCK;
        }
    }
}

#[cfg(test)]
#[path = "system_tests.rs"]
pub(crate) mod tests;
