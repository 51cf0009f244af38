//! The 70 mm rocket's flight from the guide to impact (seed 004, sec. 5).
//! Sec. 5's equations are garbled (V_p for V̇_p, a gravity sign, duplicated
//! factors: ../shared/notes/models.md); they are the same spatial
//! point-mass-plus-attitude model of an unguided, spinning, finned rocket
//! as seed 001's, whose corrected form [`crate::bm21::flight`] already
//! integrates (12 states, ISA atmosphere, drag, normal force, static and
//! damping moments, gyroscopic terms). Flown here with the 70 mm rocket's
//! data and started from the WW-4 model's exit: the rocket's speed along
//! the guide, the guide's elevation and pitch rate, the guide's own
//! velocity, the spin the motor's roll moment gave it on the guide, and
//! the motor burning on from its time on the guide.
//!
//! `assumed:` (no 70 mm aerodynamic data in the seeds or the notes): the
//! same coefficients as the 9M22U's (a finned rocket of the same layout:
//! C_Nα 10/rad, static margin 2 calibres, C_mq −1000, C_lp −0.1, the same
//! drag curve over Mach). The flight model's constant mass flow is set so
//! that its mass and thrust equal the guide's past the 10 ms rise (found
//! by the SciPy twin's author: the plain mean thrust left a 13.5 g step at
//! the exit and 0.42 % of the impulse out).

use rt_core::model::{RoundExit, RoundImpact};

/// RK4 step of the 70 mm rocket's flights, s: 10 ms (the test
/// `ten_millisecond_steps_agree_with_one_millisecond_ones`: range and
/// deviation within a centimetre; the 16 s flight costs a tenth of 1 ms
/// steps': BENCHMARKS.md, the SciPy twin).
pub const STEP_S: f64 = 1e-2;

use super::rocket::RocketParams;
use crate::bm21::flight::{self, LaunchState, Leaving};

/// The flight model's parameters for the 70 mm rocket.
pub fn flight_params(r: &RocketParams) -> flight::RocketParams {
    let radius = 0.5 * r.diameter_m;
    // The flight's law is a constant mass flow from ignition; the guide's
    // thrust rises over `rise_s` first. Shifted by the rise's deficit
    // `P₀ rise / 2c`, the flight's mass and thrust equal the guide's at
    // every time past the rise (the exit): no step at the handover.
    let deficit = r.full_thrust_n() * r.rise_s / (2.0 * r.exhaust_velocity_m_s);
    let mass = r.mass_kg + deficit;
    flight::RocketParams {
        mass_kg: mass,
        propellant_kg: r.propellant_kg + deficit,
        burn_time_s: r.burn_time_s,
        exhaust_velocity_m_s: r.exhaust_velocity_m_s,
        // The BM-21's tube laws are not used (the exit comes from the
        // launcher's model): placeholders of the right size only.
        release_time_s: 0.0,
        exit_time_s: 0.075,
        tube_travel_m: r.travel_m,
        diameter_m: r.diameter_m,
        cn_alpha: 10.0,
        static_margin_cal: 2.0,
        cmq: -1000.0,
        clp: -0.1,
        helix_rad: 0.0,
        ix_kg_m2: 0.9 * 0.5 * mass * radius * radius,
        it_kg_m2: mass * r.length_m * r.length_m / 12.0,
    }
}

/// Flies `exit`'s rocket to impact with RK4 steps of `dt_s`.
pub fn fly_round(r: &RocketParams, roll_arm_m: f64, exit: &RoundExit, dt_s: f64) -> RoundImpact {
    let p = flight_params(r);
    let leaving = Leaving {
        speed_m_s: exit.muzzle_velocity_m_s,
        spin_rad_s: r.spin_at(exit.time_in_bore_s, roll_arm_m),
        after_ignition_s: exit.time_in_bore_s,
    };
    flight::impact_of(
        exit,
        &flight::fly_from(&p, &LaunchState::from(exit), leaving, dt_s),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ww4::rocket::tests::rocket;

    fn exit(elevation_deg: f64, pitch_rate: f64) -> RoundExit {
        RoundExit {
            round: 1,
            tube: 1,
            offset_ns: 1,
            laid_elevation_rad: 10f64.to_radians(),
            laid_traverse_rad: 0.0,
            elevation_rad: elevation_deg.to_radians(),
            traverse_rad: 0.0,
            pitch_rate_rad_s: pitch_rate,
            yaw_rate_rad_s: 0.0,
            tip_velocity_m_s: [0.0; 3],
            height_m: 2.6,
            muzzle_velocity_m_s: 40.0,
            peak_pressure_pa: 0.0,
            time_in_bore_s: 0.076,
        }
    }

    #[test]
    fn the_flights_mass_and_thrust_continue_the_guides() {
        let r = rocket();
        let p = flight_params(&r);
        for t in [0.02, 0.076, 0.5, 1.0] {
            assert!((p.mass_at(t) - r.mass_at(t)).abs() < 1e-12, "{t}");
        }
        let thrust = p.propellant_kg / p.burn_time_s * p.exhaust_velocity_m_s;
        assert!((thrust - r.full_thrust_n()).abs() < 1e-9 * thrust);
    }

    #[test]
    fn ten_millisecond_steps_agree_with_one_millisecond_ones() {
        let r = rocket();
        let k = r.roll_arm_m();
        for (deg, rate) in [(10.0, 0.0), (6.0, -0.4), (30.0, 0.2)] {
            let e = exit(deg, rate);
            let (a, b) = (fly_round(&r, k, &e, STEP_S), fly_round(&r, k, &e, 1e-3));
            assert!((a.range_m - b.range_m).abs() < 0.01, "{deg}°: {a:?} {b:?}");
            assert!(
                (a.deviation_m - b.deviation_m).abs() < 0.01,
                "{deg}°: {a:?} {b:?}"
            );
            assert!(
                (a.time_of_flight_s - b.time_of_flight_s).abs() < 1e-3,
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn a_lower_exit_angle_or_a_nose_down_rate_shortens_the_flight_as_seed_004_shows() {
        let r = rocket();
        let k = r.roll_arm_m();
        let range = |deg: f64, rate: f64| fly_round(&r, k, &exit(deg, rate), 1e-3).range_m;
        // Fig. 11: θ_p 10°, 8°, 6°.
        let (r10, r8, r6) = (range(10.0, 0.0), range(8.0, 0.0), range(6.0, 0.0));
        assert!(r10 > r8 && r8 > r6, "{r10} {r8} {r6}");
        // A 70 mm rocket of 10 kg at 10°: kilometres.
        assert!((2000.0..10000.0).contains(&r10), "{r10} m");
        // Fig. 12: θ̇_p 0, −0.2, −0.4 rad/s (towards the earth).
        let (a, b, c) = (range(10.0, 0.0), range(10.0, -0.2), range(10.0, -0.4));
        assert!(a > b && b > c, "{a} {b} {c}");
        // A planar launch deviates by the spin's drift only.
        let d = fly_round(&r, k, &exit(10.0, 0.0), 1e-3).deviation_m;
        assert!(d.abs() < 0.02 * r10, "{d} m");
    }
}
