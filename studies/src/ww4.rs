//! The WW-4's study (seed 004, secs. 4-6): one case fires the first rocket
//! of the pack from rest and follows the launcher for `FOLLOW_S`, the
//! rocket flown to impact. Scored: the guide's largest angle change from
//! its laid elevation and its RMS about the angle it settles at once the
//! rocket has left (the paper's "RMS of the guide angle" is ambiguous
//! there: the launcher without the rocket rests at a new static angle; the
//! swing about it is what vibro-isolation can lower), the platform's
//! largest heave, the rocket's exit elevation and pitch rate, its time on
//! the guide, range and deviation.
//!
//! Sweep the control law (`isolation.carrier_gain=…`,
//! `isolation.platform_gain=-0.7:0:0.1`), the mode
//! (`isolation.mode=passive,active`), the servo's bandwidth
//! (`isolation.servo_time_constant_s=…`), the carrier
//! (`carrier.input=standing,harmonic,road`), the exit angle
//! (`guide.elevation_deg=6,8,10`), the flight's initial conditions alone
//! (`--set study.exit=prescribed --param study.exit_elevation_deg=10,8,6`
//! or `study.exit_pitch_rate_rad_s=0,-0.2,-0.4`: the paper's Figs. 11-12,
//! the exit's speed and place the model's), the thrust's
//! reading (`rocket.thrust_reaction=guide,rocket`). The paper prints no
//! values to put beneath a case: no paper row.

use motion_profiles::ww4::profile::Ww4Profile;
use motion_profiles::{ModelProfile, Profile};
use rt_core::model::{Model, ModelOutput};

use crate::study::{Quantity, Result, Study, StudyOptions, invalid};

/// How long a case follows the launcher after the ignition, s.
pub const FOLLOW_S: f64 = 1.5;
/// When the rocket is ignited, s.
pub const FIRE_AT_S: f64 = 0.05;

/// The launch study.
pub struct LaunchStudy {
    quantities: Vec<Quantity>,
    flights: bool,
}

fn ww4(profile: &Profile) -> Result<&Ww4Profile> {
    match &profile.model {
        ModelProfile::Ww4(p) => Ok(p),
        _ => invalid!("the launch study needs a ww4 profile"),
    }
}

/// The guide's pitch, nose up, from a frame's quaternion (about y only).
fn pitch_up(q: [f64; 4]) -> f64 {
    -2.0 * q[1].atan2(q[3])
}

impl LaunchStudy {
    /// The study.
    pub fn new(o: &StudyOptions) -> Result<Self> {
        if let Some(n) = o.shots {
            invalid!(
                "--shots {n}: a WW-4 case is one rocket from rest (salvos are the profile's programs)"
            );
        }
        let quantities = vec![
            Quantity::new("guide_peak_rad", "guide's largest angle change", "rad"),
            Quantity::new(
                "guide_rms_rad",
                "guide's RMS about its settled angle, ignition on",
                "rad",
            ),
            Quantity::new("heave_peak_m", "platform's largest heave", "m"),
            Quantity::new("exit_elevation_deg", "exit elevation", "°"),
            Quantity::new("exit_pitch_rate_rad_s", "exit pitch rate", "rad/s"),
            Quantity::new("time_on_guide_s", "time on the guide", "s"),
            Quantity::new("range_m", "range", "m"),
            Quantity::new("deviation_m", "deviation (+ right)", "m"),
        ];
        Ok(Self {
            quantities,
            flights: o.flights,
        })
    }
}

impl Study for LaunchStudy {
    fn model(&self) -> &'static str {
        "ww4"
    }

    fn describe(&self) -> String {
        format!("the pack's first rocket from rest, the launcher followed {FOLLOW_S} s")
    }

    fn quantities(&self) -> &[Quantity] {
        &self.quantities
    }

    fn check(&self, profile: &Profile) -> Result<()> {
        ww4(profile).map(|_| ())
    }

    fn run(&self, profile: &Profile) -> Result<Vec<f64>> {
        let p = ww4(profile)?;
        let dt_ns = profile.dt_ns();
        let dt = dt_ns as f64 * 1e-9;
        let mut m = p.build(dt_ns).map_err(motion_profiles::BuildError::Ww4)?;
        let mut out = ModelOutput::default();
        let fire_tick = (FIRE_AT_S / dt).round() as u64;
        let ticks = fire_tick + (FOLLOW_S / dt).ceil() as u64;
        let (mut exit, mut trace) = (None, Vec::with_capacity(ticks as usize));
        for tick in 0..ticks {
            if tick == fire_tick
                && let Err(e) = m.fire()
            {
                invalid!("the rocket: {e}");
            }
            m.step(&mut out);
            exit = exit.or(m.take_round_exit());
            if let Some(s) = m.take_stoppage() {
                invalid!("the rocket did not leave the guide: {}", s.kind);
            }
            if tick >= fire_tick {
                trace.push((
                    pitch_up(out.launcher.orientation_xyzw),
                    out.truck.position_m[2],
                ));
            }
        }
        let Some(exit) = exit else {
            invalid!("the rocket did not leave the guide in {FOLLOW_S} s");
        };
        let settled = trace.last().map_or(0.0, |t| t.0);
        let peak = trace.iter().map(|t| t.0.abs()).fold(0.0, f64::max);
        let rms = (trace.iter().map(|t| (t.0 - settled).powi(2)).sum::<f64>() / trace.len() as f64)
            .sqrt();
        let heave = trace.iter().map(|t| t.1.abs()).fold(0.0, f64::max);
        let mut flown = exit;
        if p.study.exit == "prescribed" {
            // Seed 004's Figs. 11-12: the flight from given initial angles
            // (the rocket's speed and place are the model's).
            flown.elevation_rad = p.study.exit_elevation_deg.to_radians();
            flown.pitch_rate_rad_s = p.study.exit_pitch_rate_rad_s;
        }
        let (range, deviation) = match motion_profiles::flight_of(profile).filter(|_| self.flights)
        {
            Some(fly) => {
                let i = fly(&flown);
                (i.range_m, i.deviation_m)
            }
            None => (f64::NAN, f64::NAN),
        };
        Ok(vec![
            peak,
            rms,
            heave,
            flown.elevation_rad.to_degrees(),
            flown.pitch_rate_rad_s,
            exit.time_in_bore_s,
            range,
            deviation,
        ])
    }
}
