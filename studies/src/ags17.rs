//! The AGS-17's study (seed 003, §§ oils and flow area): one case fires a
//! burst of `study.burst_rounds` from rest and follows the gun until it
//! settles. Scored: the peak buffer force, the mean cycle and rate of
//! fire, the bolt's longest travel and how often it struck the rear stop,
//! and the barrel's largest vertical and horizontal bounce angle at a
//! muzzle exit from the second round on (the paper's limits: 0.07 rad and
//! 0.05 rad), with the first round's muzzle velocity and peak pressure.
//! Sweep the oil (`buffer.oil=steol-m,ay,petroleum`), the flow area
//! (`flow_area_scale=0.95:1.05:0.01`), the ground
//! (`vertical_stiffness_n_per_m=…`), the burst (`burst_rounds=3,5,10`).
//!
//! The paper's computed first cycle (0.1092 s, 549 rds/min), muzzle
//! velocity and peak pressure show beneath the bundled profile's case
//! (they are what it was calibrated to); its bounce limits are limits, not
//! values, and are in the labels.

use motion_profiles::ags17::model::Ags17Model;
use motion_profiles::ags17::profile::Ags17Profile;
use motion_profiles::{ModelProfile, Profile};
use rt_core::model::{Model, ModelOutput};

use crate::study::{Quantity, Result, Study, StudyOptions, invalid};

/// How long the gun is followed after the last round's ignition, s.
pub const SETTLE_S: f64 = 0.5;

/// The burst study.
pub struct BurstStudy {
    quantities: Vec<Quantity>,
    bundled: Ags17Profile,
}

fn ags17(profile: &Profile) -> Result<&Ags17Profile> {
    match &profile.model {
        ModelProfile::Ags17(p) => Ok(p),
        _ => invalid!("the burst study needs an ags17 profile"),
    }
}

impl BurstStudy {
    /// The study (the burst is the profile's `study.burst_rounds`).
    pub fn new(o: &StudyOptions) -> Result<Self> {
        if let Some(n) = o.shots {
            invalid!(
                "--shots {n}: the AGS-17's burst is the profile's study.burst_rounds (sweep it: --param burst_rounds=3,5,10)"
            );
        }
        if !o.flights {
            invalid!("--no-flight: the AGS-17's grenades are not flown");
        }
        let ModelProfile::Ags17(bundled) = motion_profiles::load("ags17")?.model else {
            invalid!("the bundled ags17 profile is not an AGS-17 profile");
        };
        let quantities = vec![
            Quantity::new("peak_buffer_force_n", "peak buffer force", "N"),
            Quantity::new("cycle_s", "mean cycle, ignition to ignition", "s"),
            Quantity::new("rate_rds_per_min", "rate of fire", "rds/min"),
            Quantity::new("bolt_travel_m", "bolt's longest travel", "m"),
            Quantity::new("rear_stop_strikes", "rear-stop strikes", "1"),
            Quantity::new(
                "bounce_v_rad",
                "max |vertical bounce| at exit, round ≥ 2 (limit 0.07)",
                "rad",
            ),
            Quantity::new(
                "bounce_h_rad",
                "max |horizontal bounce| at exit, round ≥ 2 (limit 0.05)",
                "rad",
            ),
            Quantity::new(
                "muzzle_velocity_m_s",
                "first round's muzzle velocity",
                "m/s",
            ),
            Quantity::new("peak_pressure_mpa", "first round's peak pressure", "MPa"),
            Quantity::new("first_cycle_s", "first cycle, round 1 to 2", "s"),
        ];
        Ok(Self {
            quantities,
            bundled,
        })
    }
}

impl Study for BurstStudy {
    fn model(&self) -> &'static str {
        "ags17"
    }

    fn describe(&self) -> String {
        "a burst of study.burst_rounds from rest, followed until the gun settles".into()
    }

    fn quantities(&self) -> &[Quantity] {
        &self.quantities
    }

    fn check(&self, profile: &Profile) -> Result<()> {
        ags17(profile).map(|_| ())
    }

    fn run(&self, profile: &Profile) -> Result<Vec<f64>> {
        let p = ags17(profile)?;
        let dt_ns = profile.dt_ns();
        let dt = dt_ns as f64 * 1e-9;
        let mut m = Ags17Model::new(p, dt_ns).map_err(motion_profiles::BuildError::from)?;
        let n = p.study.burst_rounds;
        for k in 0..n {
            if let Err(e) = m.fire() {
                invalid!("round {} of the burst: {e}", k + 1);
            }
        }
        let mut out = ModelOutput::default();
        let mut exits = Vec::new();
        let mut stoppage = None;
        // Long enough for the burst at a fifth of the paper's rate, then
        // the settling; it ends early once the last round is followed.
        let limit = ((f64::from(n) * 0.6 + SETTLE_S) / dt).ceil() as u64;
        let mut end = limit;
        let mut tick = 0;
        while tick < end {
            m.step(&mut out);
            while let Some(e) = m.take_round_exit() {
                let t = tick as f64 * dt + e.offset_ns as f64 * 1e-9;
                exits.push((t - e.time_in_bore_s, e));
                if exits.len() as u32 == n {
                    end = end.min(tick + (SETTLE_S / dt).ceil() as u64);
                }
            }
            if let Some(s) = m.take_stoppage() {
                stoppage = Some(s);
                break;
            }
            tick += 1;
        }
        if let Some(s) = stoppage {
            invalid!("stoppage with round {}: {}", s.round, s.kind);
        }
        if exits.len() as u32 != n {
            invalid!("{} of {n} rounds left the muzzle", exits.len());
        }
        let s = m.state();
        let cycle = if n > 1 {
            (exits[exits.len() - 1].0 - exits[0].0) / f64::from(n - 1)
        } else {
            f64::NAN
        };
        let bounce = |f: fn(&rt_core::model::RoundExit) -> f64| {
            exits
                .iter()
                .skip(1)
                .map(|(_, e)| f(e).abs())
                .fold(if n > 1 { 0.0 } else { f64::NAN }, f64::max)
        };
        let first = &exits[0].1;
        Ok(vec![
            s.peak_buffer_n,
            cycle,
            60.0 / cycle,
            s.max_travel_m,
            f64::from(s.rear_strikes),
            bounce(|e| e.elevation_rad - e.laid_elevation_rad),
            bounce(|e| e.traverse_rad - e.laid_traverse_rad),
            first.muzzle_velocity_m_s,
            first.peak_pressure_pa / 1e6,
            exits.get(1).map_or(f64::NAN, |(t, _)| t - exits[0].0),
        ])
    }

    /// The paper's computed first cycle and the first round's figures
    /// beneath the case of the bundled profile (their calibration; its
    /// cycle is one cycle, not a burst's mean).
    fn paper(&self, profile: &Profile) -> Option<Vec<f64>> {
        let p = ags17(profile).ok()?;
        let mut same = self.bundled.clone();
        same.study = p.study;
        if *p != same || p.study.burst_rounds < 2 {
            return None;
        }
        let (pk, v, t) = motion_profiles::ags17::calibrate::PAPER_COMPUTED;
        let nan = f64::NAN;
        Some(vec![nan, nan, nan, nan, nan, nan, nan, v, pk / 1e6, t])
    }
}
