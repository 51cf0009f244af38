//! The MFU's study: one launch from rest (seed 002). One case fires the
//! profile's launch pulse at tick 0 and follows the response for
//! [`WINDOW_S`]; scored as the paper states them: the launcher's drop (the
//! minimum of φ2), its peak angular velocity (minimum of dφ2) and
//! acceleration (maximum of ddφ2), the settling time, the front axle's
//! largest rise (maximum of q1) and deepest acceleration (minimum of ddq1),
//! and the truck body's peak heave and pitch accelerations (largest
//! magnitude). Sweep any numeric key — `attack_angle_deg` (α0),
//! `launch.amplitude_n_m`, `launch.duration_s` — or the pulse's shape
//! (`launch.shape=rectangular,half-sine,haversine`).
//!
//! The paper's values (§4, Figs. 2, 5, 7-9) are all at α0 = 30° with its
//! launch; a case at 30° with the bundled pulse (calibrated to the paper's
//! drop) shows them beneath ours, no other case does.

use motion_profiles::mfu::{MfuModel, MfuProfile};
use motion_profiles::{ModelProfile, Profile};
use rt_core::model::{Model, ModelOutput};

use crate::study::{Quantity, Result, Study, StudyOptions, extreme, invalid};

/// How long a case follows the response, s (the paper: the transient ends
/// within 2 s, §4).
pub const WINDOW_S: f64 = 6.0;

/// The settling band: |φ2| within this share of the drop (the bundled
/// profile's `ripple-4` program was sized by the same 2 %).
pub const SETTLING_SHARE: f64 = 0.02;

/// The paper's values at α0 = 30°, in the order of the quantities; NaN
/// where the paper gives none.
pub const PAPER_30DEG: [f64; 8] = [
    -0.065,   // φ2 drops to 0.065 rad: §4 and Fig. 5 (negative: Fig. 5's sign)
    -1.8,     // dφ2 drops to 1.8 rad/s: Fig. 7
    270.0,    // ddφ2: −50 then ≈ +270 rad/s², the larger +270: Fig. 9
    2.0,      // "in 2 seconds returns to the initial steady state": §4, Fig. 5
    0.017,    // front suspension up to 0.017 m at 30°: Fig. 2
    -5.7,     // ddq1 ≈ −5.7 m/s²: Fig. 8
    f64::NAN, // the body's acceleration: "a few cycles" of ≈ 2 m/s², no sign or peak: Fig. 8
    f64::NAN, // the body's angular acceleration: "negligible", no value: Fig. 9
];

/// The launch study.
pub struct LaunchStudy {
    quantities: Vec<Quantity>,
    /// The launch the paper's values belong to (the bundled pulse).
    paper_launch: motion_profiles::pulse::LaunchPulse,
}

impl LaunchStudy {
    /// The study (one launch per case: `--shots` does not apply).
    pub fn new(o: &StudyOptions) -> Result<Self> {
        if let Some(n) = o.shots {
            invalid!(
                "--shots {n}: a case of the MFU study is one launch (the bm21 study fires salvos)"
            );
        }
        if !o.flights {
            invalid!(
                "--no-flight: the MFU's missile is not flown (only the bm21 study flies rounds)"
            );
        }
        // The paper's values belong to its launch at 30°: the bundled
        // profile's pulse, calibrated to its drop.
        let ModelProfile::Mfu(bundled) = motion_profiles::load("mfu")?.model else {
            invalid!("the bundled mfu profile is not an MFU profile");
        };
        let quantities = vec![
            Quantity::new("launcher_drop_rad", "launcher drop, min φ2", "rad"),
            Quantity::new("launcher_min_rate_rad_per_s", "launcher min dφ2", "rad/s"),
            Quantity::new(
                "launcher_max_accel_rad_per_s2",
                "launcher max ddφ2",
                "rad/s²",
            ),
            Quantity::new("settling_s", "settling time (2 % of the drop)", "s"),
            Quantity::new("front_axle_max_m", "front axle max q1", "m"),
            Quantity::new(
                "front_axle_min_accel_m_per_s2",
                "front axle min ddq1",
                "m/s²",
            ),
            Quantity::new(
                "body_peak_heave_accel_m_per_s2",
                "truck body peak |heave acc.|",
                "m/s²",
            ),
            Quantity::new(
                "body_peak_pitch_accel_rad_per_s2",
                "truck body peak |pitch acc.|",
                "rad/s²",
            ),
        ];
        Ok(Self {
            quantities,
            paper_launch: bundled.launch,
        })
    }
}

fn mfu(profile: &Profile) -> Result<&MfuProfile> {
    match &profile.model {
        ModelProfile::Mfu(p) => Ok(p),
        _ => invalid!("the launch study needs an mfu profile"),
    }
}

impl Study for LaunchStudy {
    fn model(&self) -> &'static str {
        "mfu"
    }

    fn describe(&self) -> String {
        format!("one launch from rest, followed for {WINDOW_S} s")
    }

    fn quantities(&self) -> &[Quantity] {
        &self.quantities
    }

    fn check(&self, profile: &Profile) -> Result<()> {
        mfu(profile).map(|_| ())
    }

    fn run(&self, profile: &Profile) -> Result<Vec<f64>> {
        let p = mfu(profile)?;
        let dt_ns = profile.dt_ns();
        let dt = dt_ns as f64 * 1e-9;
        let mut m = MfuModel::new(p, dt_ns).map_err(motion_profiles::BuildError::from)?;
        if let Err(e) = m.fire() {
            invalid!("launch at tick 0: {e}");
        }
        let ticks = (WINDOW_S / dt).round() as usize;
        let mut out = ModelOutput::default();
        let mut phi2 = Vec::with_capacity(ticks);
        let (mut rate, mut acc, mut q1, mut ddq1, mut heave, mut pitch) = (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
        );
        for _ in 0..ticks {
            // q and q'' at this tick, with the pulse now acting (as the
            // frame of this tick reports them).
            let (q, _, qdd) = m.generalised();
            m.step(&mut out);
            phi2.push(out.launcher.pitch_rad());
            rate.push(out.launcher.angular_velocity_rad_per_s[1]);
            acc.push(out.launcher.angular_acceleration_rad_per_s2[1]);
            q1.push(q[0]);
            ddq1.push(qdd[0]);
            heave.push(out.truck.acceleration_m_per_s2[2]);
            pitch.push(out.truck.angular_acceleration_rad_per_s2[1]);
        }
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let drop = min(&phi2);
        let band = SETTLING_SHARE * drop.abs();
        // The last tick outside the band; settled only if that is before
        // the window's end.
        let settling = match phi2.iter().rposition(|v| v.abs() > band) {
            None => 0.0,
            Some(k) if k + 1 < phi2.len() => (k + 1) as f64 * dt,
            Some(_) => f64::NAN,
        };
        let x = |v: &[f64]| extreme(v.iter().copied()).abs();
        Ok(vec![
            drop,
            min(&rate),
            max(&acc),
            settling,
            max(&q1),
            min(&ddq1),
            x(&heave),
            x(&pitch),
        ])
    }

    /// The paper's row, for a case at 30° with the paper's launch (the
    /// bundled pulse: shape, duration and amplitude): the paper has no
    /// other.
    fn paper(&self, profile: &Profile) -> Option<Vec<f64>> {
        let p = mfu(profile).ok()?;
        ((p.geometry.attack_angle_deg - 30.0).abs() < 1e-9 && p.launch == self.paper_launch)
            .then(|| PAPER_30DEG.to_vec())
    }
}
