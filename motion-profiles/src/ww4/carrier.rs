//! The carrier's motion at the launcher's mounts (issue 15: the paper's
//! vehicle stands still; a crew also fires from a halted vehicle with its
//! engine running or from a moving one).
//!
//! The carrier's motion is an input: the launcher (hundreds of kg) does
//! not move the vehicle (`assumed:` about ten tonnes: its reaction on the
//! vehicle is left out, so the vehicle standing still stays still and the
//! control law's carrier term has nothing to act on, as in the paper).
//! Three inputs, each the vehicle body's heave `z` and pitch `θ` (nose up)
//! about its centre of mass, giving at a mount `x` m ahead of that centre
//! `y_c = z + x θ` (small pitch):
//! - standing still;
//! - harmonic heave and pitch (an idling engine, a vehicle rocking);
//! - a road of an ISO 8608 class driven at a speed: the road's elevation is
//!   a sum of sines at the spatial frequencies `n_k = k / L` (periodic over
//!   `L`, so a run of any length wraps without a seam) with the class's
//!   displacement PSD `G_d(n) = G_d(n₀) (n / n₀)⁻²`, `n₀ = 0.1 cycle/m`,
//!   random phases from a seeded generator (the same seed, the same road:
//!   runs re-simulate bit for bit), felt through a half-car (body heave and
//!   pitch on its front and rear suspension, the rear axle seeing the front
//!   axle's road a wheelbase later; tyres rigid, `assumed:`), solved per
//!   frequency in steady state and tabulated at construction over one
//!   period. Between samples the table is read by cubic Hermite
//!   interpolation of displacement and rate.

use std::f64::consts::TAU;

use nalgebra::Complex;

/// Standing still, harmonic, or a road.
#[derive(Clone, Debug, PartialEq)]
pub enum CarrierInput {
    /// The paper's case.
    Standing,
    /// Heave `heave_m sin ωt` and pitch `pitch_rad sin(ωt + phase)`.
    Harmonic {
        /// Heave amplitude, m.
        heave_m: f64,
        /// Pitch amplitude, rad.
        pitch_rad: f64,
        /// Frequency, Hz.
        frequency_hz: f64,
        /// Pitch's phase after the heave's, rad.
        pitch_phase_rad: f64,
    },
    /// A road (tabulated).
    Road(Box<RoadTable>),
}

/// The carrier's body at an instant: heave and pitch, their rates and
/// accelerations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CarrierMotion {
    /// `z`, `θ`.
    pub q: [f64; 2],
    /// `ż`, `θ̇`.
    pub qd: [f64; 2],
    /// `z̈`, `θ̈`.
    pub qdd: [f64; 2],
}

impl CarrierMotion {
    /// The vertical displacement and rate at a mount `x_m` ahead of the
    /// carrier's centre of mass.
    pub fn at(&self, x_m: f64) -> (f64, f64) {
        (self.q[0] + x_m * self.q[1], self.qd[0] + x_m * self.qd[1])
    }
}

/// A smooth start over `fade_s` (`smootherstep`, continuous to the second
/// derivative): the weight and its rate at `t`.
pub fn fade(t: f64, fade_s: f64) -> (f64, f64) {
    if fade_s <= 0.0 || t >= fade_s {
        return (1.0, 0.0);
    }
    if t <= 0.0 {
        return (0.0, 0.0);
    }
    let x = t / fade_s;
    (
        x * x * x * (10.0 + x * (-15.0 + 6.0 * x)),
        30.0 * x * x * (1.0 - x) * (1.0 - x) / fade_s,
    )
}

impl CarrierInput {
    /// The carrier's motion at `t` s.
    pub fn motion(&self, t: f64) -> CarrierMotion {
        match self {
            Self::Standing => CarrierMotion::default(),
            Self::Harmonic {
                heave_m,
                pitch_rad,
                frequency_hz,
                pitch_phase_rad,
            } => {
                let w = TAU * frequency_hz;
                let (s0, c0) = (w * t).sin_cos();
                let (s1, c1) = (w * t + pitch_phase_rad).sin_cos();
                CarrierMotion {
                    q: [heave_m * s0, pitch_rad * s1],
                    qd: [heave_m * w * c0, pitch_rad * w * c1],
                    qdd: [-heave_m * w * w * s0, -pitch_rad * w * w * s1],
                }
            }
            Self::Road(r) => r.motion(t),
        }
    }
}

/// The vehicle that carries the module, as a half-car.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfCar {
    /// Sprung mass, kg.
    pub mass_kg: f64,
    /// Pitch inertia about its centre of mass, kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// Front and rear axle from the centre of mass, m (front positive).
    pub axle_m: [f64; 2],
    /// Suspension stiffness per axle, N/m.
    pub stiffness_n_per_m: [f64; 2],
    /// Suspension damping per axle, N·s/m.
    pub damping_n_s_per_m: [f64; 2],
}

/// An ISO 8608 road class's `G_d(n₀)`, m³ (the class's geometric mean:
/// A 16, B 64, C 256, D 1024, E 4096, F 16384, G 65536, H 262144 × 10⁻⁶).
pub fn iso8608_gd0_m3(class: char) -> Option<f64> {
    let k = "ABCDEFGH".find(class.to_ascii_uppercase())?;
    Some(16e-6 * 4f64.powi(k as i32))
}

/// A road as felt by the vehicle, tabulated over one period.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadTable {
    dt_s: f64,
    /// Per sample: z, θ, ż, θ̇, z̈, θ̈.
    samples: Vec<[f64; 6]>,
}

/// splitmix64 (Steele, Lea, Flood 2014): a generator fixed by its seed on
/// every platform and crate version (the road must re-simulate bit for
/// bit; `rand`'s generators promise no stability across versions).
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The road's spatial band, cycles/m (ISO 8608's 0.011-2.83).
const BAND: (f64, f64) = (0.011, 2.83);

impl RoadTable {
    /// The road of `gd0_m3` over a period of `length_m`, seeded, driven
    /// at `speed_m_s` by `car`, tabulated every `dt_s`.
    pub fn new(
        gd0_m3: f64,
        length_m: f64,
        seed: u64,
        speed_m_s: f64,
        car: &HalfCar,
        dt_s: f64,
    ) -> Self {
        let n0 = 0.1;
        let dn = 1.0 / length_m;
        let mut rng = seed;
        let wheelbase = car.axle_m[0] - car.axle_m[1];
        // Per harmonic: ω and the complex amplitudes of z and θ.
        let harmonics: Vec<(f64, Complex<f64>, Complex<f64>)> = (1..)
            .map(|k| k as f64 * dn)
            .take_while(|&n| n <= BAND.1)
            .filter(|&n| n >= BAND.0)
            .map(|n| {
                let phase = (splitmix(&mut rng) >> 11) as f64 / (1u64 << 53) as f64 * TAU;
                let amp = (2.0 * gd0_m3 * (n / n0).powi(-2) * dn).sqrt();
                let w = TAU * n * speed_m_s;
                let road_f = Complex::from_polar(amp, phase);
                let road_r = road_f * Complex::from_polar(1.0, -TAU * n * wheelbase);
                let (z, th) = car.response(w, [road_f, road_r]);
                (w, z, th)
            })
            .collect();
        let period = length_m / speed_m_s;
        let count = (period / dt_s).round().max(1.0) as usize;
        let dt = period / count as f64;
        let samples = (0..count)
            .map(|i| {
                let t = i as f64 * dt;
                let mut s = [0.0; 6];
                for &(w, z, th) in &harmonics {
                    let e = Complex::from_polar(1.0, w * t);
                    let (a, b) = (z * e, th * e);
                    let (ad, bd) = (a * Complex::new(0.0, w), b * Complex::new(0.0, w));
                    s[0] += a.re;
                    s[1] += b.re;
                    s[2] += ad.re;
                    s[3] += bd.re;
                    s[4] -= w * w * a.re;
                    s[5] -= w * w * b.re;
                }
                s
            })
            .collect();
        Self { dt_s: dt, samples }
    }

    /// The tabulated period, s.
    pub fn period_s(&self) -> f64 {
        self.dt_s * self.samples.len() as f64
    }

    /// The motion at `t` (wrapped into the period).
    pub fn motion(&self, t: f64) -> CarrierMotion {
        let n = self.samples.len();
        let x = (t / self.dt_s).rem_euclid(n as f64);
        let i = (x.floor() as usize).min(n - 1);
        let u = x - i as f64;
        let (a, b) = (&self.samples[i], &self.samples[(i + 1) % n]);
        let h = self.dt_s;
        // Cubic Hermite on (value, rate) for q and q̇ (whose rate is q̈).
        let herm = |p0: f64, m0: f64, p1: f64, m1: f64| {
            let (u2, u3) = (u * u, u * u * u);
            (2.0 * u3 - 3.0 * u2 + 1.0) * p0
                + (u3 - 2.0 * u2 + u) * h * m0
                + (-2.0 * u3 + 3.0 * u2) * p1
                + (u3 - u2) * h * m1
        };
        let lin = |p0: f64, p1: f64| p0 + u * (p1 - p0);
        CarrierMotion {
            q: [herm(a[0], a[2], b[0], b[2]), herm(a[1], a[3], b[1], b[3])],
            qd: [herm(a[2], a[4], b[2], b[4]), herm(a[3], a[5], b[3], b[5])],
            qdd: [lin(a[4], b[4]), lin(a[5], b[5])],
        }
    }
}

impl HalfCar {
    /// Steady-state heave and pitch at `ω` under the road `w` at the
    /// front and rear axles (complex amplitudes).
    fn response(&self, w: f64, road: [Complex<f64>; 2]) -> (Complex<f64>, Complex<f64>) {
        let iw = Complex::new(0.0, w);
        // Per axle: the suspension's complex stiffness k + iωc.
        let s: [Complex<f64>; 2] =
            std::array::from_fn(|j| self.stiffness_n_per_m[j] + iw * self.damping_n_s_per_m[j]);
        let x = self.axle_m;
        let m11 = -w * w * self.mass_kg + s[0] + s[1];
        let m12 = s[0] * x[0] + s[1] * x[1];
        let m22 = -w * w * self.pitch_inertia_kg_m2 + s[0] * x[0] * x[0] + s[1] * x[1] * x[1];
        let f1 = s[0] * road[0] + s[1] * road[1];
        let f2 = s[0] * x[0] * road[0] + s[1] * x[1] * road[1];
        let det = m11 * m22 - m12 * m12;
        ((f1 * m22 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn car() -> HalfCar {
        HalfCar {
            mass_kg: 10_000.0,
            pitch_inertia_kg_m2: 20_000.0,
            axle_m: [1.6, -1.9],
            stiffness_n_per_m: [3.4e5, 3.4e5],
            damping_n_s_per_m: [2.5e4, 2.5e4],
        }
    }

    #[test]
    fn standing_is_still_and_harmonic_is_consistent() {
        assert_eq!(CarrierInput::Standing.motion(3.0), CarrierMotion::default());
        let h = CarrierInput::Harmonic {
            heave_m: 0.002,
            pitch_rad: 0.001,
            frequency_hz: 12.0,
            pitch_phase_rad: 0.5,
        };
        let (t, e) = (0.37, 1e-6);
        let (a, b, c) = (h.motion(t - e), h.motion(t), h.motion(t + e));
        for k in 0..2 {
            assert!(((c.q[k] - a.q[k]) / (2.0 * e) - b.qd[k]).abs() < 1e-6);
            assert!(((c.qd[k] - a.qd[k]) / (2.0 * e) - b.qdd[k]).abs() < 1e-4);
        }
        let (y, yd) = b.at(1.5);
        assert_eq!((y, yd), (b.q[0] + 1.5 * b.q[1], b.qd[0] + 1.5 * b.qd[1]));
    }

    #[test]
    fn the_road_is_seeded_periodic_smooth_and_rougher_by_class() {
        let road = |class: char, seed: u64| {
            RoadTable::new(
                iso8608_gd0_m3(class).expect("class"),
                200.0,
                seed,
                10.0,
                &car(),
                1e-3,
            )
        };
        let c = road('C', 7);
        assert_eq!(c, road('C', 7), "the same seed, the same road");
        assert_ne!(c, road('C', 8));
        assert!((c.period_s() - 20.0).abs() < 1e-9);
        // Periodic: no seam where the table wraps.
        let (a, b) = (c.motion(c.period_s() - 1e-7), c.motion(1e-7));
        assert!((a.q[0] - b.q[0]).abs() < 1e-6, "{a:?} {b:?}");
        // Interpolated rates agree with the displacement's slope.
        let t = 3.2104;
        let (lo, hi, mid) = (c.motion(t - 1e-5), c.motion(t + 1e-5), c.motion(t));
        assert!(((hi.q[0] - lo.q[0]) / 2e-5 - mid.qd[0]).abs() < 1e-3 * mid.qd[0].abs().max(1e-3));
        let rms = |r: &RoadTable| {
            let n = 20_000;
            ((0..n)
                .map(|i| r.motion(i as f64 * 1e-3).q[0].powi(2))
                .sum::<f64>()
                / n as f64)
                .sqrt()
        };
        let (ra, rc, re) = (rms(&road('A', 7)), rms(&c), rms(&road('E', 7)));
        // Each class up is 4x the PSD: 2x the amplitude, whatever the car.
        assert!(
            (rc / ra - 4.0).abs() < 1e-9 && (re / rc - 4.0).abs() < 1e-9,
            "{ra} {rc} {re}"
        );
        // A class C road at 10 m/s heaves a 10 t vehicle by millimetres.
        assert!(rc > 1e-3 && rc < 0.05, "{rc} m");
        assert_eq!(iso8608_gd0_m3('c'), Some(256e-6));
        assert_eq!(iso8608_gd0_m3('Z'), None);
    }

    #[test]
    fn the_fade_in_is_smooth_and_ends_at_one() {
        assert_eq!(fade(-1.0, 2.0), (0.0, 0.0));
        assert_eq!(fade(3.0, 2.0), (1.0, 0.0));
        assert_eq!(fade(0.5, 0.0), (1.0, 0.0));
        let (w, wd) = fade(1.0, 2.0);
        assert!((w - 0.5).abs() < 1e-12);
        let e = 1e-6;
        assert!(((fade(1.0 + e, 2.0).0 - fade(1.0 - e, 2.0).0) / (2.0 * e) - wd).abs() < 1e-6);
    }

    #[test]
    fn the_half_car_passes_a_slow_wave_and_filters_a_fast_one() {
        let car = car();
        let one = [Complex::new(0.01, 0.0); 2];
        let (z, th) = car.response(0.01, one);
        assert!(
            (z.norm() - 0.01).abs() < 1e-6 && th.norm() < 1e-6,
            "{z} {th}"
        );
        let (z, _) = car.response(TAU * 20.0, one);
        assert!(z.norm() < 0.01 * 0.1, "{z}");
    }
}
