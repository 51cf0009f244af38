//! Flight of one unguided, spin-stabilised 9M22U rocket (seed 001, section
//! II.B, eqs. 7-8), 12 states, fixed-step RK4 from tube exit to impact. A
//! pure function of its inputs: no allocation, no state, usable off the
//! real-time thread.
//!
//! Frames (one consistent set; the printed ones are not, see
//! `motion-profiles/notes/bm21-seed-reading.md` §6.3-6.4):
//! - earth: origin at the muzzle's ground point, x downrange at zero
//!   traverse, y to the left, z up (the paper's Z_g points down: H = −Z_g);
//! - velocity: v̂ = (cosγ cosχ, cosγ sinχ, sinγ), γ up positive, χ positive
//!   to the left (from x towards y), with the unit normals l̂ = (−sinχ,
//!   cosχ, 0) (horizontal, left) and n̂ = v̂ × l̂ (up);
//! - body: axis ê = (cosϑ cosψ, cosϑ sinψ, sinϑ), pitch ϑ nose up, yaw ψ
//!   to the left. The rates ω_y, ω_z are taken in the *non-rolling* frame
//!   (ê, ŷ_b = (−sinψ, cosψ, 0), ẑ_b = ê × ŷ_b), ω_x is the spin and ν the
//!   roll angle. The rocket is axisymmetric, so nothing depends on ν.
//!
//! Printed equations corrected:
//! - eq. 7: its first matrix is R_y(γ)R_z(χ), which does not give eq. 8's
//!   kinematics; the velocity frame here is R_z(χ)R_y(γ) (v̂ above), i.e.
//!   eq. 8's Ẋ, Ẏ and Ż (Ḣ = +V sinγ with z up).
//! - eq. 8, γ̇ and χ̇: printed with F_y (pitch) and F_z (azimuth) of a Y-up
//!   convention in a Z-down frame; used here: γ̇ = F·n̂/(mV) and
//!   χ̇ = F·l̂/(mV cosγ), which is exactly d v̂/dt = F⊥/(mV).
//! - eq. 8, "α̇, β̇, ν̇": they are the kinematics of the body attitude, not of
//!   the aerodynamic angles; used as such (ϑ̇ = −ω_y, ψ̇ = ω_z/cosϑ,
//!   ν̇ = ω_x − ω_z tanϑ in the non-rolling frame, ω_y about ŷ_b being nose
//!   down), and the total angle of attack is computed from ê and v̂.
//! - eq. 8, ω̇: Euler's equations in a rolling frame; here in the
//!   non-rolling frame, whose rate is (ω_z tanϑ, ω_y, ω_z), with I_y = I_z:
//!   I_x ω̇_x = M_x, I_t ω̇_y = M_y − I_x ω_x ω_z + I_t ω_z² tanϑ,
//!   I_t ω̇_z = M_z + I_x ω_x ω_y − I_t ω_y ω_z tanϑ (the gyroscopic terms
//!   that make a spinning rocket drift). dI/dt and jet damping neglected.
//!
//! Forces: thrust along ê while burning (mass linear in time), gravity
//! (constant g), drag −q S C_x(M) v̂, normal force q S C_Nα (ê − (ê·v̂)v̂);
//! Magnus and Coriolis neglected as the paper says; no wind. Moments:
//! static q S d C_mα (ê·v̂)(ê × v̂) with C_mα = C_Nα × static margin, pitch
//! damping q S d C_mq (d/2V) ω_⊥, roll damping q S d C_lp (d/2V) ω_x.
//!
//! Calibrated (one scalar): the effective exhaust velocity, so that the
//! unperturbed range at φ = 25° with the muzzle 2.5 m above ground is the
//! firing-table 15 400 m of seed 001 Table III (which the paper's own model
//! gave to 0.6 %): 1 807 m/s gives 15 404 m at dt = 1 ms (test
//! `bm21_flight`). The range then peaks at 19.1 km near 45-50° elevation,
//! 6 % short of the published 20.4 km maximum (not fitted). Everything else
//! is sourced or assumed below.
//!
//! Range and lateral deviation are measured from the muzzle's ground point,
//! along the horizontal tube direction and perpendicular to it, positive to
//! the left. Seed 001 prints "−" for a left deflection: its LD = −lateral.

use rt_core::model::{RoundExit, RoundImpact};
use std::f64::consts::PI;

/// Standard gravity, m/s² (ISA 1976).
const G: f64 = 9.80665;
/// Number of states: V, γ, χ, ϑ, ψ, ν, ω_x, ω_y, ω_z, X, Y, H.
const N: usize = 12;
type State = [f64; N];

/// The rocket's parameters (9M22U unless built otherwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RocketParams {
    /// Mass before ignition, kg (models.md: "about 66-67 kg"; 66.6).
    pub mass_kg: f64,
    /// Propellant mass, kg (models.md: 20.45 kg).
    pub propellant_kg: f64,
    /// Burn time from ignition, s (models.md: "about 1.88 s").
    pub burn_time_s: f64,
    /// Effective exhaust velocity, m/s, so thrust = ṁ·c and total impulse
    /// = propellant × c (assumed constant thrust; calibrated, see the
    /// module doc: 1 807 m/s, i.e. 184 s, at the low end for a double-base
    /// motor: it also absorbs the model's other errors, drag law first).
    pub exhaust_velocity_m_s: f64,
    /// Detent release t_k, s (seed 000, eq. 20: 0.025 s).
    pub release_time_s: f64,
    /// Muzzle exit t_c, s (seed 000, eq. 21: 0.121 s).
    pub exit_time_s: f64,
    /// Travel in the tube, m (assumed: the BM-21 tube, about 3.0 m, the
    /// rocket's rear leaving the muzzle).
    pub tube_travel_m: f64,
    /// Calibre, m (models.md: 122 mm); reference area π d²/4.
    pub diameter_m: f64,
    /// Normal-force slope C_Nα, 1/rad (assumed: 10, a body with four
    /// wrap-around fins of about one calibre span).
    pub cn_alpha: f64,
    /// Static margin, calibres, CG ahead of the centre of pressure (assumed:
    /// 2.0, usual for a finned artillery rocket); C_mα = C_Nα × margin.
    pub static_margin_cal: f64,
    /// Pitch-damping derivative C_mq per (ω d / 2V) (assumed: −1000, from
    /// −2 C_Nα,fins (ℓ/d)² with C_Nα,fins ≈ 8 and fins ℓ ≈ 8 calibres aft).
    pub cmq: f64,
    /// Net roll damping C_lp per (ω_x d / 2V) (assumed: −0.1; the canted
    /// fins' driving moment, not modelled, is taken to nearly balance the
    /// fins' damping, so the spin decays slowly).
    pub clp: f64,
    /// Helix angle of the tube's groove, rad (seed 000 eq. 21's γ, value not
    /// given; assumed 3.5°, giving ω_x = 2 V₀ tanγ/d ≈ 63 rad/s = 10 rev/s).
    pub helix_rad: f64,
    /// Axial moment of inertia at ignition, kg·m² (assumed: ½ m r² × 0.9).
    pub ix_kg_m2: f64,
    /// Transverse moment of inertia at ignition, kg·m² (assumed: m L²/12
    /// for L = 2.87 m, the 9M22U's length). Both inertias scale with mass.
    pub it_kg_m2: f64,
}

impl RocketParams {
    /// The 9M22U (sources and assumptions on each field).
    pub fn m9m22u() -> Self {
        Self {
            mass_kg: 66.6,
            propellant_kg: 20.45,
            burn_time_s: 1.88,
            exhaust_velocity_m_s: 1807.0,
            release_time_s: 0.025,
            exit_time_s: 0.121,
            tube_travel_m: 3.0,
            diameter_m: 0.122,
            cn_alpha: 10.0,
            static_margin_cal: 2.0,
            cmq: -1000.0,
            clp: -0.1,
            helix_rad: 3.5f64.to_radians(),
            ix_kg_m2: 0.9 * 0.5 * 66.6 * 0.061 * 0.061,
            it_kg_m2: 66.6 * 2.87 * 2.87 / 12.0,
        }
    }

    /// Speed at muzzle exit relative to the tube, m/s: uniform acceleration
    /// from rest over the tube travel between release and exit,
    /// V₀ = 2 L/(t_c − t_k) = 62.5 m/s (assumed law). The mean thrust alone
    /// would give about half of that: the motor's ignition peak or a
    /// shorter travel would reconcile them; the range depends little on V₀
    /// (the calibration absorbs it).
    pub fn exit_speed_m_s(&self) -> f64 {
        2.0 * self.tube_travel_m / (self.exit_time_s - self.release_time_s)
    }

    /// Spin at muzzle exit from the groove, rad/s (positive: clockwise seen
    /// from behind, right-handed about the axis; sense assumed).
    pub fn exit_spin_rad_s(&self) -> f64 {
        2.0 * self.exit_speed_m_s() * self.helix_rad.tan() / self.diameter_m
    }

    /// Mass flow while burning, kg/s.
    fn mass_flow(&self) -> f64 {
        self.propellant_kg / self.burn_time_s
    }

    /// Mass at `t` s after ignition, kg.
    pub fn mass_at(&self, t: f64) -> f64 {
        self.mass_kg - self.mass_flow() * t.clamp(0.0, self.burn_time_s)
    }
}

/// The launcher's state when the rocket leaves the tube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaunchState {
    /// Tube elevation above the horizontal, rad.
    pub elevation_rad: f64,
    /// Tube traverse, rad, positive to the right seen from behind the
    /// launcher (so the tube's azimuth in the earth frame is −traverse).
    pub traverse_rad: f64,
    /// Tube pitch rate at exit, rad/s, positive nose (muzzle) up.
    pub pitch_rate_rad_s: f64,
    /// Tube yaw rate at exit, rad/s: the rate of the traverse angle about
    /// the vertical, positive to the right like the traverse.
    pub yaw_rate_rad_s: f64,
    /// Tube-tip velocity, earth frame (x downrange at zero traverse, y left,
    /// z up), m/s.
    pub tip_velocity_m_s: [f64; 3],
    /// Muzzle height above the ground, m (≥ 0).
    pub height_m: f64,
}

impl LaunchState {
    /// A launcher at rest: the tube at `elevation_rad`, zero traverse, the
    /// muzzle `height_m` above ground.
    pub fn at_rest(elevation_rad: f64, height_m: f64) -> Self {
        Self {
            elevation_rad,
            traverse_rad: 0.0,
            pitch_rate_rad_s: 0.0,
            yaw_rate_rad_s: 0.0,
            tip_velocity_m_s: [0.0; 3],
            height_m,
        }
    }
}

/// What a flight gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightResult {
    /// Range along the horizontal tube direction at impact, m.
    pub range_m: f64,
    /// Lateral deviation at impact, m, positive to the left (seed 001's LD
    /// is −lateral).
    pub lateral_m: f64,
    /// Time from muzzle exit to impact, s.
    pub time_of_flight_s: f64,
    /// Highest point above the ground, m.
    pub apex_m: f64,
    /// Speed at impact, m/s.
    pub impact_speed_m_s: f64,
    /// Highest Mach number reached.
    pub max_mach: f64,
}

/// The International Standard Atmosphere (1976) from −1 to 32 km geometric
/// height: (density kg/m³, speed of sound m/s). Its three lowest layers
/// (lapse −6.5 K/km to 11 km, isothermal to 20 km, +1 K/km to 32 km) in
/// geopotential height; above 32 km the third layer is extended.
pub fn standard_atmosphere(h_m: f64) -> (f64, f64) {
    const R: f64 = 287.052_87;
    const R_EARTH: f64 = 6_356_766.0;
    let h = R_EARTH * h_m / (R_EARTH + h_m);
    let (t, p) = if h <= 11_000.0 {
        let t = 288.15 - 0.0065 * h;
        (t, 101_325.0 * (t / 288.15).powf(G / (0.0065 * R)))
    } else if h <= 20_000.0 {
        (
            216.65,
            22_632.06 * (-G * (h - 11_000.0) / (R * 216.65)).exp(),
        )
    } else {
        let t = 216.65 + 0.001 * (h - 20_000.0);
        (t, 5_474.889 * (t / 216.65).powf(-G / (0.001 * R)))
    };
    (p / (R * t), (1.4 * R * t).sqrt())
}

/// Drag-law knots (Mach, C_x), assumed: no 9M22U data is published. The
/// shape is that of finned rockets and shells in general (e.g. the 1943
/// reference law and McCoy's finned-projectile curves): a subsonic plateau,
/// the transonic rise from M 0.8 to a peak at M 1.1, a supersonic decay;
/// the level (0.30 subsonic, 0.58 peak) is typical of a 122 mm rocket with
/// a pointed nose and wrap-around fins, power off.
const CX_KNOTS: [(f64, f64); 12] = [
    (0.0, 0.30),
    (0.6, 0.30),
    (0.8, 0.31),
    (0.9, 0.36),
    (1.0, 0.50),
    (1.1, 0.58),
    (1.2, 0.57),
    (1.5, 0.50),
    (2.0, 0.41),
    (2.5, 0.35),
    (3.0, 0.31),
    (4.0, 0.27),
];

/// Drag coefficient C_x(M) of the 9M22U (reference area π d²/4): a
/// monotone piecewise cubic (Fritsch-Carlson) through the assumed knots
/// above (0.30 to M 0.6, 0.50 at M 1.0, peak 0.58 at M 1.1, 0.41 at M 2,
/// 0.27 at M 4), continuously differentiable, flat beyond M 4.
pub fn drag_coefficient(mach: f64) -> f64 {
    let k = &CX_KNOTS;
    let n = k.len();
    let m = mach.clamp(k[0].0, k[n - 1].0);
    let i = k[..n - 1]
        .iter()
        .rposition(|&(x, _)| x <= m)
        .unwrap_or(0)
        .min(n - 2);
    let slope = |j: usize| (k[j + 1].1 - k[j].1) / (k[j + 1].0 - k[j].0);
    // Fritsch-Carlson tangents: harmonic mean, zero at extrema and ends.
    let tangent = |j: usize| {
        if j == 0 || j == n - 1 {
            return 0.0;
        }
        let (a, b) = (slope(j - 1), slope(j));
        if a * b <= 0.0 {
            0.0
        } else {
            let (wa, wb) = (k[j + 1].0 - k[j].0, k[j].0 - k[j - 1].0);
            let (w1, w2) = (2.0 * wa + wb, wa + 2.0 * wb);
            (w1 + w2) / (w1 / a + w2 / b)
        }
    };
    let h = k[i + 1].0 - k[i].0;
    let s = (m - k[i].0) / h;
    let (h00, h10) = (
        2.0 * s.powi(3) - 3.0 * s * s + 1.0,
        s.powi(3) - 2.0 * s * s + s,
    );
    let (h01, h11) = (-2.0 * s.powi(3) + 3.0 * s * s, s.powi(3) - s * s);
    h00 * k[i].1 + h10 * h * tangent(i) + h01 * k[i + 1].1 + h11 * h * tangent(i + 1)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The state derivative at `t` s after ignition; `burning` holds over a
/// whole RK4 (sub)step so that the thrust cut-off falls on a step boundary.
fn derivative(p: &RocketParams, t: f64, s: &State, burning: bool) -> State {
    let [v, gam, chi, th, psi, _nu, wx, wy, wz, _, _, h] = *s;
    let m = p.mass_at(t);
    let (ix, it) = (p.ix_kg_m2 * m / p.mass_kg, p.it_kg_m2 * m / p.mass_kg);
    let (rho, a) = standard_atmosphere(h);
    let (d, area) = (p.diameter_m, PI * p.diameter_m * p.diameter_m / 4.0);
    let qs = 0.5 * rho * v * v * area;
    let (sg, cg, sc, cc) = (gam.sin(), gam.cos(), chi.sin(), chi.cos());
    let vh = [cg * cc, cg * sc, sg];
    let lh = [-sc, cc, 0.0];
    let nh = [-sg * cc, -sg * sc, cg];
    let (st, ct, sp, cp) = (th.sin(), th.cos(), psi.sin(), psi.cos());
    let e = [ct * cp, ct * sp, st];
    let yb = [-sp, cp, 0.0];
    let zb = cross(e, yb);
    let cos_a = dot(e, vh);
    let thrust = if burning {
        p.mass_flow() * p.exhaust_velocity_m_s
    } else {
        0.0
    };
    let cx = drag_coefficient(v / a);
    let mut f = [0.0, 0.0, -m * G];
    for k in 0..3 {
        f[k] += thrust * e[k] + qs * p.cn_alpha * (e[k] - cos_a * vh[k]) - qs * cx * vh[k];
    }
    let m_static = cross(e, vh).map(|c| qs * d * p.cn_alpha * p.static_margin_cal * cos_a * c);
    let damp = qs * d * d / (2.0 * v);
    let mx = damp * p.clp * wx;
    let my = dot(m_static, yb) + damp * p.cmq * wy;
    let mz = dot(m_static, zb) + damp * p.cmq * wz;
    let frame_x = wz * st / ct;
    [
        dot(f, vh) / m,
        dot(f, nh) / (m * v),
        dot(f, lh) / (m * v * cg),
        -wy,
        wz / ct,
        wx - frame_x,
        mx / ix,
        (my - ix * wx * wz + it * frame_x * wz) / it,
        (mz + ix * wx * wy - it * frame_x * wy) / it,
        v * cg * cc,
        v * cg * sc,
        v * sg,
    ]
}

fn rk4(p: &RocketParams, t: f64, s: &State, h: f64, burning: bool) -> State {
    let add = |a: &State, k: &State, c: f64| -> State {
        let mut r = *a;
        r.iter_mut().zip(k).for_each(|(x, y)| *x += c * y);
        r
    };
    let k1 = derivative(p, t, s, burning);
    let k2 = derivative(p, t + h / 2.0, &add(s, &k1, h / 2.0), burning);
    let k3 = derivative(p, t + h / 2.0, &add(s, &k2, h / 2.0), burning);
    let k4 = derivative(p, t + h, &add(s, &k3, h), burning);
    let mut r = *s;
    for i in 0..N {
        r[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    r
}

/// One step of `h` from `t`, split at burn-out if it falls inside.
fn advance(p: &RocketParams, t: f64, s: &State, h: f64) -> State {
    let tb = p.burn_time_s;
    if t < tb && t + h > tb {
        let mid = rk4(p, t, s, tb - t, true);
        rk4(p, tb, &mid, t + h - tb, false)
    } else {
        rk4(p, t, s, h, t < tb)
    }
}

/// Flies the rocket from tube exit to impact (the first descent through
/// the ground, H = 0) with fixed RK4 steps of `dt_s` (1 ms is converged to
/// well under a metre); the last step is shortened to land on the ground.
///
/// Initial state: velocity = V₀ along the tube + tip velocity; attitude =
/// tube direction; transverse rates = tube rates; spin from the groove.
/// The clock starts at muzzle exit, t_c after ignition: the rocket is then
/// 1.3 kg lighter and burns on for 1.76 s (the step is split at burn-out).
/// Valid for elevations between 0 and about 75°; the flight is cut at 600 s.
///
/// # Panics
/// If `dt_s` is not a positive finite number.
pub fn fly(p: &RocketParams, launch: &LaunchState, dt_s: f64) -> FlightResult {
    fly_from(
        p,
        launch,
        Leaving {
            speed_m_s: p.exit_speed_m_s(),
            spin_rad_s: p.exit_spin_rad_s(),
            after_ignition_s: p.exit_time_s,
        },
        dt_s,
    )
}

/// How a rocket leaves its tube or guide when its launcher's model says
/// (the WW-4's: from the rocket's own motion on the guide) rather than
/// [`RocketParams`]' assumed laws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leaving {
    /// Speed along the tube relative to it, m/s.
    pub speed_m_s: f64,
    /// Spin, rad/s.
    pub spin_rad_s: f64,
    /// Time from ignition, s (the motor burns on from there).
    pub after_ignition_s: f64,
}

/// [`fly`] from the exit `leaving` describes.
///
/// # Panics
/// If `dt_s` is not a positive finite number.
pub fn fly_from(
    p: &RocketParams,
    launch: &LaunchState,
    leaving: Leaving,
    dt_s: f64,
) -> FlightResult {
    assert!(dt_s > 0.0 && dt_s.is_finite(), "dt_s must be > 0");
    let (phi, az) = (launch.elevation_rad, -launch.traverse_rad);
    let v0 = leaving.speed_m_s;
    let e0 = [phi.cos() * az.cos(), phi.cos() * az.sin(), phi.sin()];
    let vel: [f64; 3] = std::array::from_fn(|k| v0 * e0[k] + launch.tip_velocity_m_s[k]);
    let speed = dot(vel, vel).sqrt();
    let mut s: State = [
        speed,
        (vel[2] / speed).asin(),
        vel[1].atan2(vel[0]),
        phi,
        az,
        0.0,
        leaving.spin_rad_s,
        -launch.pitch_rate_rad_s,
        -launch.yaw_rate_rad_s * phi.cos(),
        0.0,
        0.0,
        launch.height_m,
    ];
    let t0 = leaving.after_ignition_s;
    let mut t = t0;
    let mach = |s: &State| s[0] / standard_atmosphere(s[11]).1;
    let (mut apex, mut max_mach) = (s[11], mach(&s));
    while t - t0 < 600.0 {
        let next = advance(p, t, &s, dt_s);
        if next[11] < 0.0 && next[11] < s[11] {
            // Land on H = 0: secant guess, then Newton on the step length.
            let mut h = dt_s * s[11] / (s[11] - next[11]);
            for _ in 0..4 {
                let y = advance(p, t, &s, h);
                let h_dot = y[0] * y[1].sin();
                if h_dot < -1e-9 {
                    h = (h - y[11] / h_dot).clamp(0.0, dt_s);
                }
            }
            s = advance(p, t, &s, h);
            t += h;
            break;
        }
        s = next;
        t += dt_s;
        apex = apex.max(s[11]);
        max_mach = max_mach.max(mach(&s));
    }
    let (x, y) = (s[9], s[10]);
    FlightResult {
        range_m: x * az.cos() + y * az.sin(),
        lateral_m: -x * az.sin() + y * az.cos(),
        time_of_flight_s: t - t0,
        apex_m: apex,
        impact_speed_m_s: s[0],
        max_mach,
    }
}

impl From<&RoundExit> for LaunchState {
    fn from(e: &RoundExit) -> Self {
        Self {
            elevation_rad: e.elevation_rad,
            traverse_rad: e.traverse_rad,
            pitch_rate_rad_s: e.pitch_rate_rad_s,
            yaw_rate_rad_s: e.yaw_rate_rad_s,
            tip_velocity_m_s: e.tip_velocity_m_s,
            height_m: e.height_m,
        }
    }
}

/// Flies the round of `exit` ([`fly`] with RK4 steps of `dt_s`) and gives
/// its impact against the aim: range along the laid direction and the
/// deviation from it, positive to the right (the launcher's motion at exit
/// turns the rocket away from the laid direction; that error is part of
/// the deviation).
pub fn fly_round(p: &RocketParams, exit: &RoundExit, dt_s: f64) -> RoundImpact {
    impact_of(exit, &fly(p, &LaunchState::from(exit), dt_s))
}

/// The impact of `exit`'s round from its flight `f`: range along the laid
/// direction and the deviation from it, positive to the right.
pub fn impact_of(exit: &RoundExit, f: &FlightResult) -> RoundImpact {
    // Impact point in the earth frame (x at zero traverse, y left), from
    // the range and lateral along the exit azimuth…
    let az = -exit.traverse_rad;
    let x = f.range_m * az.cos() - f.lateral_m * az.sin();
    let y = f.range_m * az.sin() + f.lateral_m * az.cos();
    // …then against the laid azimuth.
    let aim = -exit.laid_traverse_rad;
    RoundImpact {
        exit: *exit,
        range_m: x * aim.cos() + y * aim.sin(),
        deviation_m: -(-x * aim.sin() + y * aim.cos()),
        time_of_flight_s: f.time_of_flight_s,
        apex_m: f.apex_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_atmosphere_matches_isa_tables() {
        let (rho0, a0) = standard_atmosphere(0.0);
        assert!((rho0 - 1.225).abs() < 1e-3 && (a0 - 340.29).abs() < 0.01);
        let (rho11, a11) = standard_atmosphere(11_000.0);
        assert!((rho11 - 0.3648).abs() < 1e-3 && (a11 - 295.1).abs() < 0.2);
        let (rho20, _) = standard_atmosphere(20_000.0);
        assert!((rho20 - 0.0889).abs() < 1e-3, "{rho20}");
        let (rho30, _) = standard_atmosphere(30_000.0);
        assert!((rho30 - 0.01841).abs() < 2e-4, "{rho30}");
        // Continuous at the layer boundaries.
        for hb in [11_019.0, 20_063.0] {
            let (lo, hi) = (
                standard_atmosphere(hb - 0.01),
                standard_atmosphere(hb + 0.01),
            );
            assert!((lo.0 - hi.0).abs() < 1e-6 && (lo.1 - hi.1).abs() < 1e-4);
        }
    }

    #[test]
    fn the_drag_law_is_smooth_and_shaped() {
        let (mut prev, mut peak) = (drag_coefficient(0.0), (0.0, 0.0));
        for i in 1..=5000 {
            let m = i as f64 * 0.001;
            let c = drag_coefficient(m);
            assert!((c - prev).abs() < 0.002, "jump at M {m}");
            if c > peak.1 {
                peak = (m, c);
            }
            prev = c;
        }
        assert!((1.0..=1.2).contains(&peak.0), "{peak:?}");
        assert_eq!(drag_coefficient(0.3), 0.30);
        assert!(drag_coefficient(3.0) < drag_coefficient(2.0));
        assert_eq!(drag_coefficient(6.0), drag_coefficient(4.0));
    }
}
