//! Platform profiles: the bundled one loads; broken ones are refused at load
//! with a message naming the key and what is wrong.

use motion_profiles::{BUNDLED_PLATFORMS, DEFAULT_PLATFORM, load_platform, platform};

const DT: u64 = 1_000_000;

fn bundled() -> &'static str {
    BUNDLED_PLATFORMS
        .iter()
        .find(|(n, _)| *n == DEFAULT_PLATFORM)
        .expect("default bundled")
        .1
}

fn load_edited(from: &str, to: &str) -> String {
    load_edits(&[(from, to)])
}

fn load_edits(edits: &[(&str, &str)]) -> String {
    let mut text = bundled().to_string();
    for (from, to) in edits {
        assert!(
            text.contains(from),
            "fixture text {from:?} not in the profile"
        );
        text = text.replacen(from, to, 1);
    }
    match platform::platform_from_text("edited.toml", &text, DT) {
        Ok(_) => panic!("{edits:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_bundled_platform_loads_and_is_reachable_at_neutral_and_park() {
    let p = load_platform(DEFAULT_PLATFORM, DT).expect("loads");
    let c = &p.config;
    let l = c.geometry.lengths(&[0.0; 6]);
    let mid = 0.5 * (c.actuators.min_length_m + c.actuators.max_length_m);
    assert!((l[0] - mid).abs() < 2e-4, "neutral at mid-stroke: {l:?}");
    let park = c.geometry.lengths(&c.park_pose());
    assert!(
        park.iter()
            .all(|x| *x > c.actuators.min_length_m + c.stroke_margin_m)
    );
    let b = c.validate(1e-3).expect("valid");
    assert!(b.park_s().max(b.estop_s()) <= c.park_time_s, "{b:?}");
}

#[test]
fn an_unreachable_neutral_pose_is_refused() {
    let e = load_edited("neutral_height_m = 0.6607", "neutral_height_m = 0.95");
    assert!(
        e.contains("geometry.neutral_height_m") && e.contains("neutral pose is unreachable"),
        "{e}"
    );
    assert!(e.contains("actuator 1 would be"), "{e}");
}

#[test]
fn inconsistent_limits_are_refused() {
    let e = load_edited("min_m = -0.241", "min_m = 0.3");
    assert!(
        e.contains("`limits.surge.min_m` = 0.3 m") && e.contains("must lie in [-5, -0.001] m"),
        "{e}"
    );
    let e = load_edited("max_length_m = 0.99336", "max_length_m = 0.5");
    assert!(
        e.contains("actuators.max_length_m") && e.contains("longer than min_length_m"),
        "{e}"
    );
    let e = load_edited("park_time_s = 5.0", "park_time_s = 3.0");
    assert!(
        e.contains("`safety.park_time_s`") && e.contains("3 s is shorter than"),
        "{e}"
    );
    let e = load_edits(&[
        ("park_time_s = 5.0", "park_time_s = 1.0"),
        ("ramp_s = 2.0", "ramp_s = 0.2"),
    ]);
    assert!(
        e.contains("safety.park_time_s") && e.contains("shorter than"),
        "{e}"
    );
    let e = load_edited("velocity_m_s = 1.5", "velocity_m_s = 0.6");
    assert!(
        e.contains("actuators.velocity_m_s") && e.contains("inconsistent limits"),
        "{e}"
    );
    let e = load_edited("park_heave_m = -0.175", "park_heave_m = -0.3");
    assert!(e.contains("safety.park_heave_m"), "{e}");
    let e = load_edited("jerk_m_s3 = 250.0", "jerk_m_s3 = 0.5");
    assert!(
        e.contains("limits.surge.jerk") && e.contains("too small"),
        "{e}"
    );
    let e = load_edited("max_deg = 15.0", "max_deg = 40.0");
    assert!(e.contains("tilt.max_deg"), "{e}");
    let e = load_edited("order = 2", "order = 3");
    assert!(e.contains("washout.roll") && e.contains("must be 2"), "{e}");
}

#[test]
fn a_singular_geometry_is_refused() {
    // Six vertical actuators: no stiffness in surge, sway or yaw.
    let start = bundled().find("[geometry]").expect("table");
    let end = bundled().find("[actuators]").expect("table");
    let joints = "[geometry]\nlayout = \"joints\"\nneutral_height_m = 0.85\n\
        base_joints_m = [[0.7,0.0,0.0],[0.35,0.6,0.0],[-0.35,0.6,0.0],[-0.7,0.0,0.0],[-0.35,-0.6,0.0],[0.35,-0.6,0.0]]\n\
        top_joints_m = [[0.7,0.0,0.0],[0.35,0.6,0.0],[-0.35,0.6,0.0],[-0.7,0.0,0.0],[-0.35,-0.6,0.0],[0.35,-0.6,0.0]]\n\n";
    let text = format!("{}{joints}{}", &bundled()[..start], &bundled()[end..]);
    let e = platform::platform_from_text("vertical.toml", &text, DT)
        .expect_err("singular")
        .to_string();
    assert!(e.contains("singular geometry"), "{e}");
}

#[test]
fn unknown_keys_are_refused_with_their_place() {
    let e = load_edited("[tilt]\nscale = 0.3", "[tilt]\nscale = 0.3\nrate = 3");
    assert!(e.contains("edited.toml:") && e.contains("rate"), "{e}");
}

#[test]
fn a_cueing_stage_built_for_another_tick_is_refused() {
    let p = load_platform(DEFAULT_PLATFORM, 2_000_000).expect("loads at 500 Hz");
    let cueing = rt_core::cueing::Cueing::new(p.config, 2_000_000).expect("stage");
    let motion_profiles::ModelProfile::Mfu(m) = motion_profiles::load("mfu").expect("mfu").model
    else {
        panic!("the bundled mfu profile is an MFU")
    };
    let model = motion_profiles::mfu::MfuModel::new(&m, DT).expect("model");
    let exec = rt_core::Executive::new(model, 10, None, rt_core::Handoff::new(8));
    let e = exec.with_platform(cueing).err().expect("refused");
    assert!(
        e.to_string().contains("2000000 ns") && e.to_string().contains("1000000 ns"),
        "{e}"
    );
}

#[test]
fn a_prefilter_outside_the_ticks_band_is_refused() {
    let e = load_edited(
        "input_limit_deg_s2 = 5000.0",
        "input_limit_deg_s2 = 5000.0\nprefilter_hz = 0.0",
    );
    assert!(e.contains("cueing.prefilter_hz"), "{e}");
    let e = load_edited(
        "input_limit_deg_s2 = 5000.0",
        "input_limit_deg_s2 = 5000.0\nprefilter_hz = 200.0",
    );
    assert!(
        e.contains("cueing.prefilter_hz") && e.contains("200"),
        "{e}"
    );
    // The gunner's platform has one and loads.
    let p = load_platform("hexapod-6dof-gunner", DT).expect("loads");
    assert!(p.config.prefilter_rad_s.is_some());
}
