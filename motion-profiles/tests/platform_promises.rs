//! Regression tests of the platform's promises, one per defect found from
//! the outside (issue 12): each runs the MFU's launch through the cueing
//! stage with the commands that broke a promise and checks, tick by tick,
//! every limit and every promise (`common`).

mod common;

use common::{Checker, Promises, pva};
use motion_profiles::platform::platform_from_text;
use motion_profiles::{BUNDLED_PLATFORMS, DEFAULT_PLATFORM, ModelProfile, mfu::MfuModel};
use rt_core::cueing::{Cueing, PlatformCommand, PlatformState};
use rt_core::frame::PlatformSetpoint;
use rt_core::model::{Model, ModelOutput};

fn bundled() -> &'static str {
    BUNDLED_PLATFORMS
        .iter()
        .find(|(n, _)| *n == DEFAULT_PLATFORM)
        .expect("bundled")
        .1
}

/// The bundled platform with `edits` (`(table, key, value)`: the key's
/// line in that table replaced).
fn edited(edits: &[(&str, &str, &str)]) -> String {
    let mut t: toml::Table = toml::from_str(bundled()).expect("parses");
    for (table, key, value) in edits {
        let mut v = &mut t;
        for part in table.split('.') {
            v = v
                .get_mut(part)
                .and_then(|x| x.as_table_mut())
                .expect("table");
        }
        let parsed: toml::Table = toml::from_str(&format!("x = {value}")).expect("value");
        assert!(v.contains_key(*key), "{table}.{key} is in the profile");
        v.insert(key.to_string(), parsed["x"].clone());
    }
    toml::to_string(&t).expect("serialises")
}

/// One tick's result.
struct Tick {
    sp: PlatformSetpoint,
    state: PlatformState,
}

/// The MFU launching at `fire_ticks` through the platform `text` at ticks
/// of `dt_ns`, with `commands` at their ticks; every tick checked against
/// every limit and promise.
fn drive(
    text: &str,
    dt_ns: u64,
    ticks: u64,
    fire_ticks: &[u64],
    commands: &[(u64, PlatformCommand)],
) -> (Cueing, Vec<Tick>) {
    let p = platform_from_text("edited.toml", text, dt_ns).expect("accepted");
    let ModelProfile::Mfu(m) = motion_profiles::load("mfu").expect("mfu").model else {
        panic!("mfu")
    };
    let mut model = MfuModel::new(&m, dt_ns).expect("model");
    let mut c = Cueing::new(p.config.clone(), dt_ns).expect("stage");
    let mut chk = Checker::new(&p.config, dt_ns as f64 * 1e-9);
    let mut pr = Promises::new(&c);
    let mut out = ModelOutput::default();
    let mut trace = Vec::new();
    for k in 0..ticks {
        for (_, cmd) in commands.iter().filter(|(t, _)| *t == k) {
            pr.command(&mut c, k, *cmd).expect("promise");
        }
        if fire_ticks.contains(&k) {
            model.fire().expect("fires");
        }
        model.step(&mut out);
        let (sp, _) = c.tick(&out.truck, &out.launcher, out.shot_index, true);
        chk.check(k, &sp).expect("within every limit");
        pr.tick(&mut c, k).expect("every promise kept");
        trace.push(Tick {
            sp,
            state: c.state(),
        });
    }
    assert_eq!(c.stats().unproven, 0);
    assert_eq!(c.stats().plan_refusals, 0);
    (c, trace)
}

fn heave(c: &Cueing, sp: &PlatformSetpoint) -> f64 {
    pva(c.config(), sp).0[2]
}

#[test]
fn an_estop_one_tick_after_engage_goes_down_without_rising() {
    // Was: the e-stop drove the platform up from park to neutral at full
    // speed (0.285 m/s, 4.65 m/s²), then down; parked at 4.61 s.
    let (c, trace) = drive(
        bundled(),
        1_000_000,
        6000,
        &[],
        &[
            (3000, PlatformCommand::Engage),
            (3001, PlatformCommand::EStop),
        ],
    );
    let park = c.config().park_heave_m;
    let after: Vec<&Tick> = trace[3001..].iter().collect();
    let top = after
        .iter()
        .map(|t| heave(&c, &t.sp))
        .fold(f64::MIN, f64::max);
    assert!(
        top - park < 1e-6,
        "rose {} m above park after the e-stop",
        top - park
    );
    let parked = after
        .iter()
        .position(|t| t.state == PlatformState::Parked)
        .expect("parks");
    // The brake to rest and a descent of nanometres.
    assert!(
        parked as u64 <= c.bounds().brake_ticks + 10,
        "parked {parked} ticks after the e-stop"
    );
    // From park, an e-stop moves nothing at all.
    let (c, trace) = drive(
        bundled(),
        1_000_000,
        2000,
        &[],
        &[(1000, PlatformCommand::EStop)],
    );
    assert!(
        trace
            .iter()
            .all(|t| t.state == PlatformState::Parked && heave(&c, &t.sp) == park)
    );
}

/// The platform of the never-ending e-stop: pitch jerk 2000 °/s³, the
/// rotational channels at scale 1000 with corners at 0.5 rad/s.
fn hard_rotation(park_time: &str) -> String {
    edited(&[
        ("limits.pitch", "jerk_deg_s3", "2000.0"),
        ("washout.roll", "scale", "1000.0"),
        ("washout.roll", "omega_rad_s", "0.5"),
        ("washout.pitch", "scale", "1000.0"),
        ("washout.pitch", "omega_rad_s", "0.5"),
        ("washout.yaw", "scale", "1000.0"),
        ("washout.yaw", "omega_rad_s", "0.5"),
        ("safety", "park_time_s", park_time),
    ])
}

#[test]
fn an_estop_against_a_fighting_cue_parks_within_park_time() {
    // Was: after 800 s still in e-stop, pitch cycling ±2.39°, the gate
    // limiting in 506 000 frames (park_time_s = 760, accepted then).
    let e = platform_from_text("edited.toml", &hard_rotation("760.0"), 1_000_000)
        .expect_err("760 s is beyond any platform's park time")
        .to_string();
    assert!(
        e.contains("`safety.park_time_s`") && e.contains("(0, 600] s"),
        "{e}"
    );
    let (c, trace) = drive(
        &hard_rotation("5.0"),
        1_000_000,
        12_000,
        &[4000],
        &[(0, PlatformCommand::Engage), (4500, PlatformCommand::EStop)],
    );
    let parked = trace[4500..]
        .iter()
        .position(|t| t.state == PlatformState::Parked)
        .expect("parks");
    assert!(
        parked as f64 * 1e-3 <= c.bounds().estop_s(),
        "{parked} ticks, bound {} s",
        c.bounds().estop_s()
    );
    assert!(
        trace[4500 + parked..]
            .iter()
            .all(|t| t.state == PlatformState::Parked)
    );
}

#[test]
fn a_park_with_a_slow_axis_and_a_strong_cue_parks_within_park_time() {
    // Was: parks 5.03-5.08 s against park_time_s = 5 (heave velocity
    // 0.0905 m/s, the translational channel at scale 1000, order 2, corner
    // 0.05 rad/s), and profiles like it that never parked at all.
    let text = edited(&[
        ("limits.heave", "velocity_m_s", "0.0905"),
        ("washout.surge", "scale", "1000.0"),
        ("washout.surge", "order", "2"),
        ("washout.surge", "omega_rad_s", "0.05"),
        ("washout.sway", "scale", "1000.0"),
        ("washout.sway", "order", "2"),
        ("washout.sway", "omega_rad_s", "0.05"),
        ("washout.heave", "scale", "1000.0"),
        ("washout.heave", "order", "2"),
        ("washout.heave", "omega_rad_s", "0.05"),
    ]);
    // The loader's answer for park_time_s = 5: what it needs, named.
    match platform_from_text("edited.toml", &text, 1_000_000) {
        Ok(_) => {}
        Err(e) => {
            let e = e.to_string();
            assert!(
                e.contains("`safety.park_time_s`")
                    && e.contains("shorter than")
                    && e.contains("limits.heave.velocity_m_s = 0.0905 m/s"),
                "{e}"
            );
        }
    }
    let text = text.replace("park_time_s = 5.0", "park_time_s = 8.0");
    for (park_at, estop_at) in [(4600, None), (4100, Some(4400)), (5000, Some(7000))] {
        let mut cmds = vec![
            (0, PlatformCommand::Engage),
            (park_at, PlatformCommand::Park),
        ];
        if let Some(e) = estop_at {
            cmds.push((e, PlatformCommand::EStop));
        }
        let (c, trace) = drive(&text, 1_000_000, 16_000, &[4000], &cmds);
        let parked = trace[park_at as usize..]
            .iter()
            .position(|t| t.state == PlatformState::Parked)
            .expect("parks");
        assert!(
            parked as f64 * 1e-3 <= c.bounds().park_s(),
            "{parked} ticks, bound {} s",
            c.bounds().park_s()
        );
    }
}

#[test]
fn parked_is_the_park_pose_at_rest_at_every_tick_rate() {
    // Was: 36 cases in which the setpoint still moved after the state said
    // parked (up to 0.1 mm, on the bundled platform at 250 Hz too).
    for dt_ns in [4_000_000u64, 2_000_000, 1_000_000] {
        let per_s = 1_000_000_000 / dt_ns;
        let (c, trace) = drive(
            bundled(),
            dt_ns,
            12 * per_s,
            &[4 * per_s],
            &[
                (0, PlatformCommand::Engage),
                (4 * per_s + per_s / 10, PlatformCommand::Park),
            ],
        );
        let park = c.config().park_pose();
        let lengths = c.config().geometry.lengths(&park);
        let first = trace
            .iter()
            .skip(4 * per_s as usize)
            .position(|t| t.state == PlatformState::Parked)
            .expect("parks");
        for t in &trace[4 * per_s as usize + first..] {
            let (p, v, a) = pva(c.config(), &t.sp);
            assert_eq!(t.state, PlatformState::Parked);
            assert_eq!(v, [0.0; 6]);
            assert_eq!(a, [0.0; 6]);
            assert_eq!(t.sp.actuator_length_m, lengths);
            for i in [0, 1, 3, 4, 5] {
                assert_eq!(p[i], 0.0);
            }
            assert_eq!(
                t.sp.position_m[2],
                park[2] + c.config().geometry.neutral_height_m
            );
        }
    }
}

#[test]
fn engage_waits_for_a_park_to_finish_and_for_an_estop_to_park() {
    let (c, trace) = drive(
        bundled(),
        1_000_000,
        9000,
        &[],
        &[
            (0, PlatformCommand::Engage),
            (1000, PlatformCommand::Park),
            (1001, PlatformCommand::Engage),
            (1002, PlatformCommand::EStop),
            (1003, PlatformCommand::Engage),
            (1004, PlatformCommand::Park),
        ],
    );
    let parked = trace
        .iter()
        .position(|t| t.state == PlatformState::Parked && t.sp.position_m[2] > 0.0)
        .expect("parks");
    assert!(parked > 1000 && (parked - 1002) as f64 * 1e-3 <= c.bounds().estop_s());
}

/// Issue 18: an output's controller in the safety loop. Waiting holds
/// engage back without a fault; a fault while the MFU's launch moves the
/// platform e-stops it and it parks within the e-stop bound, every frame
/// from the fault on flagged PLATFORM_FAULT; engage is refused, naming the
/// output, until the output reports ready; then it engages again.
#[test]
fn a_controller_fault_estops_flags_and_holds_engage_until_ready() {
    use rt_core::cueing::{OutputCause, OutputChange, OutputHealth, PlatformRefusal};
    use rt_core::frame::flags;
    let dt_ns = 1_000_000;
    let p = platform_from_text("bundled.toml", bundled(), dt_ns).expect("accepted");
    let ModelProfile::Mfu(m) = motion_profiles::load("mfu").expect("mfu").model else {
        panic!("mfu")
    };
    let mut model = MfuModel::new(&m, dt_ns).expect("model");
    let mut c = Cueing::new(p.config.clone(), dt_ns).expect("stage");
    let mut chk = Checker::new(&p.config, dt_ns as f64 * 1e-9);
    let mut out = ModelOutput::default();
    let change = |health, cause| OutputChange {
        output: 2,
        health,
        cause,
    };
    c.output(change(OutputHealth::Waiting, OutputCause::Connecting));
    assert_eq!(
        c.command(PlatformCommand::Engage),
        Err(PlatformRefusal::Output {
            output: 2,
            fault: false,
            cause: OutputCause::Connecting
        })
    );
    c.output(change(OutputHealth::Ready, OutputCause::Healthy));
    c.command(PlatformCommand::Engage)
        .expect("engages once ready");
    let (fire, fault) = (6000, 6100);
    let mut parked_at = None;
    for k in 0..20_000u64 {
        if k == fire {
            model.fire().expect("fires");
        }
        if k == fault {
            assert_eq!(c.state(), PlatformState::Active);
            c.output(change(OutputHealth::Fault, OutputCause::Silent));
            assert_eq!(c.state(), PlatformState::EStop);
        }
        model.step(&mut out);
        let (sp, f) = c.tick(&out.truck, &out.launcher, out.shot_index, true);
        chk.check(k, &sp).expect("within every limit");
        assert_eq!(f & flags::PLATFORM_FAULT != 0, k >= fault, "tick {k}");
        if k > fault && parked_at.is_none() && c.state() == PlatformState::Parked {
            parked_at = Some(k);
        }
    }
    let parked_at = parked_at.expect("parks after the fault");
    assert!((parked_at - fault) as f64 * 1e-3 <= c.bounds().estop_s());
    let refused = c.command(PlatformCommand::Engage);
    assert_eq!(
        refused,
        Err(PlatformRefusal::Output {
            output: 2,
            fault: true,
            cause: OutputCause::Silent
        })
    );
    assert!(
        refused
            .expect_err("refused")
            .to_string()
            .contains("output 3's controller faulted"),
        "the reason names the output"
    );
    c.output(change(OutputHealth::Ready, OutputCause::Healthy));
    c.command(PlatformCommand::Engage)
        .expect("engages once healthy");
    model.step(&mut out);
    let (_, f) = c.tick(&out.truck, &out.launcher, out.shot_index, true);
    assert_eq!(f & flags::PLATFORM_FAULT, 0);
    assert_eq!(c.state(), PlatformState::Engaging);
}
