//! The calibration of the three unknowns seed 003's headline figures
//! determine — charge, burning impulse, groove area — to its computed peak
//! pressure, muzzle velocity and automatic cycle, and the measurement the
//! calibration and its test share.

use rt_core::model::{Model, ModelOutput};

use super::model::Ags17Model;
use super::profile::Ags17Profile;

/// Seed 003's computed figures (§ results, Figs. 13-14): peak chamber
/// pressure, Pa; muzzle velocity, m/s; the automatic's cycle, s.
pub const PAPER_COMPUTED: (f64, f64, f64) = (108.576e6, 183.149, 0.1092);
/// The measurements seed 003 quotes beside them (Bien et al. 2021):
/// 112.58 MPa, 187.88 m/s, 517 rds/min.
pub const PAPER_MEASURED: (f64, f64, f64) = (112.58e6, 187.88, 60.0 / 517.0);

/// What a two-round burst from rest shows: the first round's peak
/// pressure (Pa) and muzzle velocity (m/s), and the time from its ignition
/// to the second's (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shot {
    /// Peak chamber pressure, Pa.
    pub peak_pa: f64,
    /// Muzzle velocity, m/s.
    pub muzzle_m_s: f64,
    /// Ignition to the next ignition, s.
    pub cycle_s: f64,
}

/// Fires a burst of two from rest on the profile's model and measures it;
/// `None` if a round did not leave or the second did not fire within 1 s.
pub fn measure(p: &Ags17Profile) -> Option<Shot> {
    let mut m = Ags17Model::new(p, p.sim.dt_ns).ok()?;
    m.fire().ok()?;
    m.fire().ok()?;
    let dt = p.sim.dt_ns as f64 * 1e-9;
    let mut out = ModelOutput::default();
    let mut exits = Vec::new();
    for tick in 0..(1.0 / dt) as u64 {
        m.step(&mut out);
        while let Some(e) = m.take_round_exit() {
            let t = tick as f64 * dt + e.offset_ns as f64 * 1e-9;
            exits.push((t - e.time_in_bore_s, e));
        }
        if m.take_stoppage().is_some() || exits.len() == 2 {
            break;
        }
    }
    let [(t1, e1), (t2, _)] = exits.as_slice() else {
        return None;
    };
    Some(Shot {
        peak_pa: e1.peak_pressure_pa,
        muzzle_m_s: e1.muzzle_velocity_m_s,
        cycle_s: t2 - t1,
    })
}

/// The unknowns: charge (kg), burning impulse (Pa·s), groove area (m²).
pub fn unknowns(p: &Ags17Profile) -> [f64; 3] {
    [
        p.round.charge_kg,
        p.round.impulse_pa_s,
        p.buffer.groove_area_m2,
    ]
}

fn with(p: &Ags17Profile, u: &[f64; 3]) -> Ags17Profile {
    let mut q = p.clone();
    q.round.charge_kg = u[0];
    q.round.impulse_pa_s = u[1];
    q.buffer.groove_area_m2 = u[2];
    q
}

fn residual(p: &Ags17Profile, u: &[f64; 3], target: (f64, f64, f64)) -> Option<[f64; 3]> {
    let s = measure(&with(p, u))?;
    Some([
        (s.peak_pa / target.0).ln(),
        (s.muzzle_m_s / target.1).ln(),
        (s.cycle_s / target.2).ln(),
    ])
}

/// Newton's method on the logarithms of the unknowns against those of the
/// figures, the Jacobian by forward differences (1 %, above the events' rounding): the unknowns that give
/// `target` from the profile's as a start, and the largest relative error
/// left. `None` if a trial does not fire.
pub fn fit(p: &Ags17Profile, target: (f64, f64, f64)) -> Option<([f64; 3], f64)> {
    let mut u = unknowns(p);
    let mut r = residual(p, &u, target)?;
    for _ in 0..12 {
        let err = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if err < 1e-5 {
            break;
        }
        let mut j = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let mut v = u;
            v[k] *= 1.0 + 1e-2;
            let rk = residual(p, &v, target)?;
            for i in 0..3 {
                j[(i, k)] = (rk[i] - r[i]) / (1.0f64 + 1e-2).ln();
            }
        }
        let step = j.lu().solve(&nalgebra::Vector3::from(r))?;
        // Damped: at most a factor e^0.5 per iteration.
        let scale = (0.5 / step.amax()).min(1.0);
        for k in 0..3 {
            u[k] *= (-scale * step[k]).exp();
        }
        r = residual(p, &u, target)?;
    }
    let err = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    Some((u, err.exp_m1()))
}
