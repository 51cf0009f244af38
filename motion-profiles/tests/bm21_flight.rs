//! The 9M22U flight model (seed 001, eqs. 7-8, corrected): its one
//! calibration against the firing table (seed 001 Table III: 15 400 m at
//! 25°), the range-elevation curve against the published maximum (about
//! 20.4 km), edge inputs, the launcher's perturbations and step convergence.

use motion_profiles::bm21::flight::{FlightResult, LaunchState, RocketParams, fly};

/// The muzzle height used throughout, m (assumed: a BM-21 pack at 25°).
const HEIGHT_M: f64 = 2.5;
const DT_S: f64 = 1e-3;

fn at(elevation_deg: f64) -> LaunchState {
    LaunchState::at_rest(elevation_deg.to_radians(), HEIGHT_M)
}

fn flight(launch: &LaunchState) -> FlightResult {
    fly(&RocketParams::m9m22u(), launch, DT_S)
}

#[test]
fn the_range_at_25_degrees_is_the_firing_table_value() {
    let r = flight(&at(25.0));
    println!("25°: {r:?}");
    assert!((r.range_m - 15_400.0).abs() < 0.03 * 15_400.0, "{r:?}");
    // Sensible side quantities: supersonic burn-out, a 2-3 km apex, about
    // 40 s of flight, a drift to the left of tens of metres at most.
    assert!((1.5..3.0).contains(&r.max_mach), "{r:?}");
    assert!((1_500.0..4_000.0).contains(&r.apex_m), "{r:?}");
    assert!((30.0..60.0).contains(&r.time_of_flight_s), "{r:?}");
    assert!(r.lateral_m > 0.0 && r.lateral_m < 100.0, "{r:?}");
}

#[test]
fn range_peaks_near_the_published_maximum_and_is_unimodal() {
    let table: Vec<(f64, f64)> = (3..=12)
        .map(|i| {
            let e = 5.0 * i as f64;
            (e, flight(&at(e)).range_m)
        })
        .collect();
    println!("{table:?}");
    let (peak_i, &(peak_e, peak_r)) = table
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .expect("a table");
    assert!((18_000.0..=22_500.0).contains(&peak_r), "{table:?}");
    assert!((40.0..=55.0).contains(&peak_e), "{table:?}");
    for w in table[..=peak_i].windows(2) {
        assert!(w[1].1 > w[0].1, "not rising before the peak: {table:?}");
    }
    for w in table[peak_i..].windows(2) {
        assert!(w[1].1 < w[0].1, "not falling after the peak: {table:?}");
    }
}

#[test]
fn edge_inputs_give_finite_sensible_flights() {
    let low = flight(&at(0.5));
    println!("0.5°: {low:?}");
    for v in [low.range_m, low.lateral_m, low.time_of_flight_s, low.apex_m] {
        assert!(v.is_finite(), "{low:?}");
    }
    assert!(low.range_m > 0.0 && low.range_m < 3_000.0, "{low:?}");
    assert!(low.time_of_flight_s < 5.0, "{low:?}");

    let base = flight(&at(25.0));
    let up = flight(&LaunchState {
        tip_velocity_m_s: [0.0, 0.0, 1.0],
        ..at(25.0)
    });
    let d = up.range_m - base.range_m;
    println!("tip +1 m/s up: {d:+.1} m");
    assert!(d > 0.0 && d < 0.02 * base.range_m, "{d}");

    let again = flight(&at(25.0));
    let bits = |r: &FlightResult| {
        [
            r.range_m,
            r.lateral_m,
            r.time_of_flight_s,
            r.apex_m,
            r.impact_speed_m_s,
            r.max_mach,
        ]
        .map(f64::to_bits)
    };
    assert_eq!(bits(&base), bits(&again));
}

#[test]
fn a_nose_up_rate_at_exit_lengthens_the_range_below_the_optimum() {
    // At 25° (below the ~47° optimum) a nose-up tube rate raises the
    // departure angle (the finned rocket weathercocks about its nose, and
    // the thrust follows the nose), so the range grows.
    let base = flight(&at(25.0));
    let r = flight(&LaunchState {
        pitch_rate_rad_s: 0.01,
        ..at(25.0)
    });
    let d = r.range_m - base.range_m;
    println!("pitch rate +0.01 rad/s: {d:+.1} m");
    assert!(d > 0.0 && d < 0.05 * base.range_m, "{d}");
}

#[test]
fn traverse_and_yaw_rate_act_in_the_stated_directions() {
    // Traverse only rotates the firing plane (no Coriolis, no wind).
    let base = flight(&at(25.0));
    let turned = flight(&LaunchState {
        traverse_rad: 30f64.to_radians(),
        ..at(25.0)
    });
    assert!((turned.range_m - base.range_m).abs() < 1e-6, "{turned:?}");
    assert!(
        (turned.lateral_m - base.lateral_m).abs() < 1e-6,
        "{turned:?}"
    );
    // A rate of traverse to the right sends the rocket to the right.
    let r = flight(&LaunchState {
        yaw_rate_rad_s: 0.01,
        ..at(25.0)
    });
    println!(
        "yaw rate +0.01 rad/s (right): lateral {:+.1} m",
        r.lateral_m - base.lateral_m
    );
    assert!(r.lateral_m < base.lateral_m, "{r:?}");
}

#[test]
fn the_range_converges_with_the_step() {
    let p = RocketParams::m9m22u();
    let coarse = fly(&p, &at(25.0), 1e-3);
    let fine = fly(&p, &at(25.0), 5e-4);
    println!("dt 1 ms vs 0.5 ms: {:.4} m", coarse.range_m - fine.range_m);
    assert!((coarse.range_m - fine.range_m).abs() < 1.0);
    assert!((coarse.lateral_m - fine.lateral_m).abs() < 0.1);
}

#[test]
fn a_round_is_scored_against_the_aim() {
    use motion_profiles::bm21::flight::fly_round;
    use rt_core::model::RoundExit;
    let p = RocketParams::m9m22u();
    let exit = |traverse_deg: f64| RoundExit {
        round: 1,
        tube: 1,
        offset_ns: 0,
        laid_elevation_rad: 25f64.to_radians(),
        laid_traverse_rad: 30f64.to_radians(),
        elevation_rad: 25f64.to_radians(),
        traverse_rad: traverse_deg.to_radians(),
        pitch_rate_rad_s: 0.0,
        yaw_rate_rad_s: 0.0,
        tip_velocity_m_s: [0.0; 3],
        height_m: 2.5,
        muzzle_velocity_m_s: 0.0,
        peak_pressure_pa: 0.0,
        time_in_bore_s: 0.0,
    };
    // Along the aim: range and lateral as `fly` gives them, the deviation
    // in seed 001's sign (− = left; `fly`'s lateral is + left).
    let on = fly_round(&p, &exit(30.0), 1e-3);
    let f = fly(&p, &LaunchState::from(&exit(30.0)), 1e-3);
    assert!((on.range_m - f.range_m).abs() < 1e-6);
    assert!((on.deviation_m + f.lateral_m).abs() < 1e-6);
    assert_eq!(on.time_of_flight_s, f.time_of_flight_s);
    // A tube turned 0.1° right of the aim at exit lands about
    // range · 0.1° ≈ 27 m further right, at the same range.
    let off = fly_round(&p, &exit(30.1), 1e-3);
    let expected = on.range_m * 0.1f64.to_radians();
    assert!(
        ((off.deviation_m - on.deviation_m) - expected).abs() < 0.02 * expected,
        "{} vs {}",
        off.deviation_m - on.deviation_m,
        expected
    );
    assert!((off.range_m - on.range_m).abs() < 1.0);
}
