//! Every key of a platform profile, its unit and its admissible range
//! ([`crate::keys`]), in the file's units (m, degrees). The ranges are what
//! no motion platform of a crew trainer exceeds (a DOF range of 5 m or 80°,
//! a jerk of 10⁶ m/s³), narrow enough that every state the gate computes
//! stays finite; the loader (`rt_core::cueing::validate`) then checks what
//! the keys decide together (the stroke against its margin, the park pose
//! inside the heave range, the tilt inside roll and pitch, a tick the
//! filters can be discretised for) and the time bounds of park and e-stop.

use crate::keys::Key;

macro_rules! linear {
    ($dof:literal, $doc:literal) => {
        [
            Key::num(
                concat!("limits.", $dof, ".min_m"),
                "m",
                -5.0,
                -1e-3,
                concat!($doc, ": lowest, from neutral"),
            ),
            Key::num(
                concat!("limits.", $dof, ".max_m"),
                "m",
                1e-3,
                5.0,
                concat!($doc, ": highest"),
            ),
            Key::pos(
                concat!("limits.", $dof, ".velocity_m_s"),
                "m/s",
                20.0,
                concat!($doc, ": |velocity|"),
            ),
            Key::pos(
                concat!("limits.", $dof, ".acceleration_m_s2"),
                "m/s²",
                1e3,
                concat!($doc, ": |acceleration|"),
            ),
            Key::pos(
                concat!("limits.", $dof, ".jerk_m_s3"),
                "m/s³",
                1e6,
                concat!($doc, ": |jerk|"),
            ),
        ]
    };
}

macro_rules! angular {
    ($dof:literal, $doc:literal) => {
        [
            Key::num(
                concat!("limits.", $dof, ".min_deg"),
                "°",
                -80.0,
                -0.06,
                concat!($doc, ": lowest, from neutral"),
            ),
            Key::num(
                concat!("limits.", $dof, ".max_deg"),
                "°",
                0.06,
                80.0,
                concat!($doc, ": highest"),
            ),
            Key::pos(
                concat!("limits.", $dof, ".velocity_deg_s"),
                "°/s",
                1e3,
                concat!($doc, ": |rate|"),
            ),
            Key::pos(
                concat!("limits.", $dof, ".acceleration_deg_s2"),
                "°/s²",
                1e5,
                concat!($doc, ": |acceleration|"),
            ),
            Key::pos(
                concat!("limits.", $dof, ".jerk_deg_s3"),
                "°/s³",
                1e7,
                concat!($doc, ": |jerk|"),
            ),
        ]
    };
}

macro_rules! channel {
    ($dof:literal, $orders:literal) => {
        [
            Key::num(
                concat!("washout.", $dof, ".scale"),
                "",
                -1e4,
                1e4,
                "the cue's scale (negative flips it)",
            ),
            Key::int(concat!("washout.", $dof, ".order"), "", 2, 3, $orders),
            Key::pos(
                concat!("washout.", $dof, ".omega_rad_s"),
                "rad/s",
                1e3,
                "the high-pass's corner",
            ),
            Key::pos(
                concat!("washout.", $dof, ".zeta"),
                "",
                10.0,
                "its damping ratio",
            ),
            Key::pos(
                concat!("washout.", $dof, ".omega_b_rad_s"),
                "rad/s",
                1e3,
                "the third order's first-order corner (order 3)",
            )
            .optional(),
        ]
    };
}

const LIMITS: [[Key; 5]; 6] = [
    linear!("surge", "surge"),
    linear!("sway", "sway"),
    linear!("heave", "heave"),
    angular!("roll", "roll"),
    angular!("pitch", "pitch"),
    angular!("yaw", "yaw"),
];

const WASHOUT: [[Key; 5]; 6] = [
    channel!("surge", "2 or 3"),
    channel!("sway", "2 or 3"),
    channel!("heave", "2 or 3"),
    channel!("roll", "2 (rotations)"),
    channel!("pitch", "2 (rotations)"),
    channel!("yaw", "2 (rotations)"),
];

const REST: [Key; 33] = [
    Key::text("name", 64, "the platform's name"),
    Key::text("description", 200, "what it is").optional(),
    Key::choice(
        "geometry.layout",
        &["symmetric", "joints"],
        "joints in pairs on two circles, or each given",
    ),
    Key::pos(
        "geometry.base_radius_m",
        "m",
        10.0,
        "symmetric: the base joints' circle",
    )
    .optional(),
    Key::pos(
        "geometry.top_radius_m",
        "m",
        10.0,
        "symmetric: the top joints' circle",
    )
    .optional(),
    Key::num(
        "geometry.base_pair_angle_rad",
        "rad",
        0.0,
        2.0,
        "symmetric: between a base pair's joints",
    )
    .optional(),
    Key::num(
        "geometry.top_pair_angle_rad",
        "rad",
        0.0,
        2.0,
        "symmetric: between a top pair's joints",
    )
    .optional(),
    Key::points(
        "geometry.base_joints_m",
        "m",
        6,
        3,
        -10.0,
        10.0,
        "joints: the base joints' centres",
    )
    .optional(),
    Key::points(
        "geometry.top_joints_m",
        "m",
        6,
        3,
        -10.0,
        10.0,
        "joints: the top joints' centres",
    )
    .optional(),
    Key::pos(
        "geometry.neutral_height_m",
        "m",
        10.0,
        "the top's centre above the base's at neutral",
    ),
    Key::pos(
        "actuators.min_length_m",
        "m",
        10.0,
        "joint centre to joint centre, shortest",
    ),
    Key::pos("actuators.max_length_m", "m", 10.0, "longest"),
    Key::pos("actuators.velocity_m_s", "m/s", 100.0, "|velocity|"),
    Key::pos("actuators.acceleration_m_s2", "m/s²", 1e4, "|acceleration|"),
    Key::pos("actuators.jerk_m_s3", "m/s³", 1e6, "|jerk|"),
    Key::num(
        "actuators.stroke_margin_m",
        "m",
        0.0,
        10.0,
        "the end-stop cushion at each end (under a quarter of the stroke)",
    ),
    Key::num(
        "safety.park_heave_m",
        "m",
        -5.0,
        -1e-3,
        "the park pose below neutral (inside the heave range)",
    ),
    Key::pos(
        "safety.park_time_s",
        "s",
        600.0,
        "park and e-stop must be parked within this",
    ),
    Key::pos(
        "safety.ramp_s",
        "s",
        60.0,
        "the gentle moves' least duration",
    ),
    Key::pos(
        "safety.watchdog_s",
        "s",
        10.0,
        "invalid motion this long parks",
    ),
    Key::pos(
        "gate.bandwidth_rad_s",
        "rad/s",
        1e3,
        "the gate's tracking bandwidth",
    ),
    Key::choice(
        "cueing.source",
        &["truck", "launcher", "blend"],
        "the body cued",
    ),
    Key::num(
        "cueing.launcher_weight",
        "",
        0.0,
        1.0,
        "blend: the launcher's share",
    )
    .optional(),
    Key::nums(
        "cueing.point_from_truck_m",
        "m",
        3,
        -50.0,
        50.0,
        "the cueing point from the truck's frame",
    ),
    Key::nums(
        "cueing.point_from_launcher_m",
        "m",
        3,
        -50.0,
        50.0,
        "from the launcher's",
    ),
    Key::num("cueing.onset_s", "s", 0.0, 10.0, "a launch's onset window"),
    Key::pos(
        "cueing.input_limit_m_s2",
        "m/s²",
        1e4,
        "the inputs' clip, linear",
    ),
    Key::pos("cueing.input_limit_deg_s2", "°/s²", 5e5, "angular"),
    Key::pos(
        "cueing.prefilter_hz",
        "Hz",
        1e4,
        "the inputs' low-pass (at least ten ticks a period)",
    )
    .optional(),
    Key::num(
        "tilt.scale",
        "",
        -100.0,
        100.0,
        "the tilt coordination's scale",
    ),
    Key::pos("tilt.omega_rad_s", "rad/s", 1e3, "its low-pass corner"),
    Key::pos("tilt.zeta", "", 10.0, "its damping ratio"),
    Key::pos(
        "tilt.rate_limit_deg_s",
        "°/s",
        1e3,
        "its rate (at most roll's and pitch's)",
    ),
];

const TILT_MAX: Key = Key::pos(
    "tilt.max_deg",
    "°",
    68.75,
    "its angle (inside roll's and pitch's ranges)",
);

/// Every key of a platform profile, in the file's order (its
/// `[output.NAME]` tables have their own strict checks: `crate::output`).
pub fn keys() -> &'static [Key] {
    static KEYS: std::sync::LazyLock<Vec<Key>> = std::sync::LazyLock::new(|| {
        let mut v: Vec<Key> = REST[..16].to_vec();
        v.extend(LIMITS.iter().flatten());
        v.extend(&REST[16..29]);
        v.extend(WASHOUT.iter().flatten());
        v.extend(&REST[29..]);
        v.push(TILT_MAX);
        v
    });
    &KEYS
}
