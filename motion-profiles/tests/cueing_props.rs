//! Property tests of the cueing stage and its safety gate on the bundled
//! platform: for arbitrary vehicle motion — huge, NaN, steps, white noise,
//! sines — and arbitrary command sequences, every setpoint stays within
//! every position, velocity, acceleration, jerk and stroke limit, and after
//! an e-stop the platform is parked within the configured time.

mod common;

use common::Checker;
use motion_profiles::{DEFAULT_PLATFORM, load_platform};
use proptest::prelude::*;
use rt_core::cueing::{Cueing, PlatformCommand, PlatformState};
use rt_core::frame::BodyKinematics;

const DT_NS: u64 = 1_000_000;
const DT: f64 = 1e-3;

#[derive(Clone, Debug)]
enum Motion {
    Rest,
    Step([f64; 6]),
    Huge(f64),
    NaN,
    Noise(f64, u64),
    Sine([f64; 6], f64),
}

#[derive(Clone, Debug)]
struct Segment {
    motion: Motion,
    ticks: u32,
    command: Option<PlatformCommand>,
    valid: bool,
}

fn motion() -> impl Strategy<Value = Motion> {
    let six = prop::array::uniform6(-200.0f64..200.0);
    prop_oneof![
        Just(Motion::Rest),
        six.clone().prop_map(Motion::Step),
        prop_oneof![
            Just(1e6),
            Just(1e30),
            Just(1e300),
            Just(f64::MAX),
            Just(-1e300)
        ]
        .prop_map(Motion::Huge),
        Just(Motion::NaN),
        (0.1f64..500.0, any::<u64>()).prop_map(|(a, s)| Motion::Noise(a, s)),
        (six, 0.1f64..80.0).prop_map(|(a, f)| Motion::Sine(a, f)),
    ]
}

fn segment() -> impl Strategy<Value = Segment> {
    (
        motion(),
        1u32..400,
        prop_oneof![
            3 => Just(None),
            2 => Just(Some(PlatformCommand::Engage)),
            1 => Just(Some(PlatformCommand::Park)),
            1 => Just(Some(PlatformCommand::EStop)),
        ],
        prop::bool::weighted(0.95),
    )
        .prop_map(|(motion, ticks, command, valid)| Segment {
            motion,
            ticks,
            command,
            valid,
        })
}

fn body(m: &Motion, k: u64, rng: &mut u64) -> BodyKinematics {
    let v: [f64; 6] = match m {
        Motion::Rest => [0.0; 6],
        Motion::Step(a) => *a,
        Motion::Huge(x) => common::huge(*x),
        Motion::NaN => common::NOT_FINITE,
        Motion::Noise(a, _) => std::array::from_fn(|_| {
            *rng ^= *rng << 13;
            *rng ^= *rng >> 7;
            *rng ^= *rng << 17;
            a * ((*rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
        }),
        Motion::Sine(a, f) => {
            let s = (2.0 * std::f64::consts::PI * f * k as f64 * DT).sin();
            a.map(|x| x * s)
        }
    };
    common::kinematics(&v)
}

fn run(segments: &[Segment]) -> Result<(), TestCaseError> {
    let cfg = load_platform(DEFAULT_PLATFORM, DT_NS)
        .expect("bundled")
        .config;
    let mut c = Cueing::new(cfg.clone(), DT_NS).expect("valid");
    let mut chk = Checker::new(&cfg, DT);
    let mut check = |k: u64, sp: &rt_core::frame::PlatformSetpoint| {
        chk.check(k, sp).map_err(TestCaseError::fail)
    };
    let mut k = 0u64;
    let mut rng = 0x1234_5678_9abc_def1u64;
    let mut shots = 0u32;
    for seg in segments {
        if let Some(cmd) = seg.command {
            let _ = c.command(cmd);
        }
        if let Motion::Noise(_, s) = seg.motion {
            rng = s | 1;
        }
        shots += 1; // every segment starts with a "launch" (onset window)
        for _ in 0..seg.ticks {
            let b = body(&seg.motion, k, &mut rng);
            let (sp, _) = c.tick(&b, &b, shots, seg.valid);
            check(k, &sp)?;
            k += 1;
        }
    }
    // E-stop with the motion still going wild: parked within park_time_s.
    c.command(PlatformCommand::EStop)
        .expect("e-stop is never refused");
    let limit = (cfg.park_time_s / DT).ceil() as u64;
    let mut parked_after = None;
    let last = segments
        .last()
        .map(|s| s.motion.clone())
        .unwrap_or(Motion::Rest);
    for t in 0..limit + 10 {
        let b = body(&last, k, &mut rng);
        let (sp, _) = c.tick(&b, &b, shots, true);
        check(k, &sp)?;
        k += 1;
        if c.state() == PlatformState::Parked && parked_after.is_none() {
            parked_after = Some(t + 1);
        }
        if c.state() == PlatformState::Parked {
            prop_assert_eq!(sp.state, PlatformState::Parked as u32);
        }
    }
    prop_assert!(
        parked_after.is_some_and(|t| t <= limit),
        "parked after {parked_after:?} ticks, limit {limit}"
    );
    let p = c.gate().pose();
    prop_assert!((p[2] - cfg.park_heave_m).abs() < 1e-3 && p[0].abs() < 1e-3 && p[3].abs() < 1e-3);
    // Then engage again and park normally, the motion still going on (valid
    // motion: engage is refused while the input is invalid, and huge inputs
    // overflow at the cueing point): active after the ramp, parked after two
    // ramps (to neutral, then down).
    let last = match last {
        Motion::NaN | Motion::Huge(_) => Motion::Rest,
        m => m,
    };
    let b = body(&last, k, &mut rng);
    let (sp, _) = c.tick(&b, &b, shots, true);
    check(k, &sp)?;
    k += 1;
    c.command(PlatformCommand::Engage)
        .expect("engage once parked");
    let ramp = (cfg.ramp_s / DT).ceil() as u64;
    let mut active = false;
    for _ in 0..ramp + 3000 {
        let b = body(&last, k, &mut rng);
        let (sp, _) = c.tick(&b, &b, shots, true);
        check(k, &sp)?;
        k += 1;
        if c.state() == PlatformState::Active {
            active = true;
            break;
        }
    }
    prop_assert!(active, "active within the ramp + 3 s");
    c.command(PlatformCommand::Park).expect("park");
    let mut parked = false;
    for _ in 0..2 * ramp + 3000 {
        let b = body(&last, k, &mut rng);
        let (sp, _) = c.tick(&b, &b, shots, true);
        check(k, &sp)?;
        k += 1;
        if c.state() == PlatformState::Parked {
            parked = true;
            break;
        }
    }
    prop_assert!(parked, "parked within two ramps + 3 s after park");
    prop_assert_eq!(
        c.stats().unproven,
        0,
        "the gate always had a proven-safe step"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn every_setpoint_stays_within_every_limit_and_estop_parks_in_time(
        segments in prop::collection::vec(segment(), 1..14)
    ) {
        run(&segments)?;
    }
}

#[test]
fn engaged_platform_under_a_violent_sine_stays_within_limits() {
    // A fixed hard case: engage, wait for active, then a large sine on all axes.
    let segs = vec![
        Segment {
            motion: Motion::Rest,
            ticks: 3000,
            command: Some(PlatformCommand::Engage),
            valid: true,
        },
        Segment {
            motion: Motion::Sine([150.0, -150.0, 150.0, 100.0, -100.0, 100.0], 0.7),
            ticks: 6000,
            command: None,
            valid: true,
        },
        Segment {
            motion: Motion::Noise(300.0, 7),
            ticks: 2000,
            command: None,
            valid: true,
        },
    ];
    run(&segs).expect("within limits");
}
