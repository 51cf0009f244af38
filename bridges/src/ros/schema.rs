//! The encoding shared by the ROS 2 bridge and the recorder: CDR (little
//! endian, the 4-byte encapsulation header RTPS and rosbag2 put in front)
//! with the same serializer RustDDS uses, and the `ros2msg` definition text
//! of every message launchsim publishes, dependencies included, in the form
//! rosbag2 writes into MCAP schemas (each dependency after a line of 80 `=`
//! and `MSG: pkg/Type`).

use rt_core::frame::MotionFrame;
use serde::Serialize;

/// CDR little-endian encapsulation header (RTPS `CDR_LE`, options 0).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A message as it goes on the wire: encapsulation header + CDR body.
pub fn encode<T: Serialize>(msg: &T) -> Result<Vec<u8>, cdr_encoding::Error> {
    let body = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(msg)?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

const SEP: &str =
    "================================================================================";

const TIME: &str = "int32 sec\nuint32 nanosec\n";
const HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const VECTOR3: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";

fn with_deps(main: &str, deps: &[(&str, &str)]) -> String {
    let mut s = main.to_string();
    for (name, text) in deps {
        s.push_str(SEP);
        s.push_str("\nMSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(text);
    }
    s
}

/// (schema name, ros2msg text) of every message type launchsim records.
pub fn definitions() -> Vec<(&'static str, String)> {
    let header_deps = [
        ("std_msgs/Header", HEADER),
        ("builtin_interfaces/Time", TIME),
    ];
    vec![
        (
            "sensor_msgs/msg/Imu",
            with_deps(
                "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n\
                 geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n\
                 geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
                &[
                    header_deps[0],
                    header_deps[1],
                    ("geometry_msgs/Quaternion", QUATERNION),
                    ("geometry_msgs/Vector3", VECTOR3),
                ],
            ),
        ),
        (
            "geometry_msgs/msg/AccelStamped",
            with_deps(
                "std_msgs/Header header\ngeometry_msgs/Accel accel\n",
                &[
                    header_deps[0],
                    header_deps[1],
                    (
                        "geometry_msgs/Accel",
                        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
                    ),
                    ("geometry_msgs/Vector3", VECTOR3),
                ],
            ),
        ),
        (
            "geometry_msgs/msg/TwistStamped",
            with_deps(
                "std_msgs/Header header\ngeometry_msgs/Twist twist\n",
                &[
                    header_deps[0],
                    header_deps[1],
                    (
                        "geometry_msgs/Twist",
                        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
                    ),
                    ("geometry_msgs/Vector3", VECTOR3),
                ],
            ),
        ),
        (
            "geometry_msgs/msg/PoseStamped",
            with_deps(
                "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
                &[
                    header_deps[0],
                    header_deps[1],
                    (
                        "geometry_msgs/Pose",
                        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
                    ),
                    ("geometry_msgs/Point", VECTOR3),
                    ("geometry_msgs/Quaternion", QUATERNION),
                ],
            ),
        ),
        (
            "std_msgs/msg/Float64MultiArray",
            with_deps(
                "std_msgs/MultiArrayLayout layout\nfloat64[] data\n",
                &[
                    (
                        "std_msgs/MultiArrayLayout",
                        "std_msgs/MultiArrayDimension[] dim\nuint32 data_offset\n",
                    ),
                    (
                        "std_msgs/MultiArrayDimension",
                        "string label\nuint32 size\nuint32 stride\n",
                    ),
                ],
            ),
        ),
        (
            "diagnostic_msgs/msg/DiagnosticArray",
            with_deps(
                "std_msgs/Header header\ndiagnostic_msgs/DiagnosticStatus[] status\n",
                &[
                    header_deps[0],
                    header_deps[1],
                    (
                        "diagnostic_msgs/DiagnosticStatus",
                        "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\n\
                         string message\nstring hardware_id\ndiagnostic_msgs/KeyValue[] values\n",
                    ),
                    ("diagnostic_msgs/KeyValue", "string key\nstring value\n"),
                ],
            ),
        ),
        (
            "launchsim_msgs/msg/LaunchEvent",
            with_deps(
                include_str!("../../../ros2/launchsim_msgs/msg/LaunchEvent.msg"),
                &header_deps,
            ),
        ),
        (
            MOTION_FRAME_SCHEMA,
            with_deps(
                include_str!("../../../ros2/launchsim_msgs/msg/MotionFrame.msg"),
                &[
                    (
                        "launchsim_msgs/BodyKinematics",
                        include_str!("../../../ros2/launchsim_msgs/msg/BodyKinematics.msg"),
                    ),
                    (
                        "launchsim_msgs/PlatformSetpoint",
                        include_str!("../../../ros2/launchsim_msgs/msg/PlatformSetpoint.msg"),
                    ),
                ],
            ),
        ),
    ]
}

/// Writer history of the per-tick topics (why so deep: `node::sensor_qos`).
pub const SENSOR_DEPTH: usize = 1000;
/// Writer history of `~/events` (reliable, volatile: it serves the event
/// loop's unsent samples and retransmissions, not late joiners). 256: a
/// quarter of a second of events at the rate limit's 1000 commands/s, 2.5
/// times the 100 that took every sample of the per-tick topics through the
/// soak; it fills with the day's events and stays (~600 bytes each with its
/// send buffer, `heaptrack`): 1000 held ~600 KiB, the soak's memory budget
/// (NOTES.md, issue 16).
pub const EVENTS_DEPTH: usize = 256;
/// Writer history of `/diagnostics` (reliable).
pub const DIAGNOSTICS_DEPTH: usize = 10;

/// The QoS a launchsim publisher offers, in the YAML rosbag2 writes into an
/// MCAP channel's `offered_qos_profiles` (required by the MCAP `ros2`
/// profile; `ros2 bag play` publishes with it): keep last `depth`, best effort
/// or reliable, volatile, deadline, lifespan and lease infinite, liveliness
/// automatic. Jazzy's rosbag2 (metadata version 9) writes the policies as
/// names, Humble's as numbers (rosbag2_storage `qos.cpp`).
pub fn offered_qos_profiles(reliable: bool, depth: usize) -> String {
    let jazzy = ros2_client::COMPILED_ROS_DISTRO.as_str() != "humble";
    let (history, reliability, durability, liveliness) = match (jazzy, reliable) {
        (true, true) => ("keep_last", "reliable", "volatile", "automatic"),
        (true, false) => ("keep_last", "best_effort", "volatile", "automatic"),
        (false, true) => ("1", "1", "2", "1"),
        (false, false) => ("1", "2", "2", "1"),
    };
    // RMW_DURATION_INFINITE as rosbag2 writes it.
    let inf = "\n    sec: 9223372036\n    nsec: 854775807";
    format!(
        "- history: {history}\n  depth: {depth}\n  reliability: {reliability}\n  \
         durability: {durability}\n  deadline:{inf}\n  lifespan:{inf}\n  \
         liveliness: {liveliness}\n  liveliness_lease_duration:{inf}\n  \
         avoid_ros_namespace_conventions: false\n"
    )
}

/// Schema name of the recorded raw frame (`ros2/launchsim_msgs/msg/MotionFrame.msg`).
pub const MOTION_FRAME_SCHEMA: &str = "launchsim_msgs/msg/MotionFrame";

/// Bytes of a [`MotionFrame`] as a CDR `launchsim_msgs/msg/MotionFrame`.
pub const MOTION_FRAME_CDR_LEN: usize = 4 + std::mem::size_of::<MotionFrame>();

/// A frame as a CDR `launchsim_msgs/msg/MotionFrame`: the encapsulation
/// header, then the frame's own 624 bytes. Every field of the repr(C) frame
/// sits at an offset that is a multiple of its size (the layout test), which
/// is where CDR aligns it, and CDR puts fixed arrays and nested structs inline
/// without length or padding: so the CDR body is the frame's memory (the
/// tests compare it with the serializer RustDDS uses). No allocation.
pub fn motion_frame_cdr(f: &MotionFrame, out: &mut [u8; MOTION_FRAME_CDR_LEN]) {
    // SAFETY: MotionFrame is repr(C) plain data without padding (its layout
    // test); the slice covers exactly the value.
    let raw = unsafe {
        std::slice::from_raw_parts(
            (f as *const MotionFrame).cast::<u8>(),
            std::mem::size_of::<MotionFrame>(),
        )
    };
    out[..4].copy_from_slice(&CDR_LE_HEADER);
    out[4..].copy_from_slice(raw);
}

/// The frame of a CDR `launchsim_msgs/msg/MotionFrame` (little endian);
/// `None` for another length or encapsulation.
pub fn motion_frame_of_cdr(data: &[u8]) -> Option<MotionFrame> {
    if data.len() != MOTION_FRAME_CDR_LEN || data[..4] != CDR_LE_HEADER {
        return None;
    }
    motion_frame_of_bytes(&data[4..])
}

/// The frame whose memory `data` is (its 624 bytes); `None` for another length.
pub fn motion_frame_of_bytes(data: &[u8]) -> Option<MotionFrame> {
    if data.len() != std::mem::size_of::<MotionFrame>() {
        return None;
    }
    // SAFETY: MotionFrame is repr(C) plain data of exactly these bytes (every
    // bit pattern is a valid value); read_unaligned copies.
    Some(unsafe { std::ptr::read_unaligned(data.as_ptr().cast::<MotionFrame>()) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msgs::{Header, Time};

    #[test]
    fn a_header_encodes_as_cdr_with_its_encapsulation() {
        let h = Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "ab".into(),
        };
        let b = encode(&h).expect("encodes");
        // header, sec, nanosec, string length 3 (with NUL), "ab\0"
        assert_eq!(&b[..4], &CDR_LE_HEADER);
        assert_eq!(&b[4..12], &[1, 0, 0, 0, 2, 0, 0, 0]);
        assert_eq!(&b[12..16], &[3, 0, 0, 0]);
        assert_eq!(&b[16..19], b"ab\0");
    }

    #[test]
    fn every_definition_names_its_dependencies() {
        for (name, text) in definitions() {
            for line in text
                .lines()
                .filter(|l| !l.starts_with("MSG:") && !l.starts_with('='))
            {
                let ty = line.split_whitespace().next().unwrap_or("");
                let base = ty.trim_end_matches("[]").split('[').next().unwrap_or("");
                if base.contains('/') {
                    assert!(
                        text.contains(&format!("MSG: {base}\n")),
                        "{name}: {base} missing"
                    );
                }
            }
        }
    }

    /// The .msg as serde structs, field by field (the order and types of
    /// ros2/launchsim_msgs/msg/*.msg), encoded with the serializer RustDDS
    /// uses: the same bytes as [`motion_frame_cdr`].
    #[derive(Serialize)]
    struct Body {
        position_m: [f64; 3],
        orientation_xyzw: [f64; 4],
        velocity_m_per_s: [f64; 3],
        angular_velocity_rad_per_s: [f64; 3],
        acceleration_m_per_s2: [f64; 3],
        angular_acceleration_rad_per_s2: [f64; 3],
        specific_force_m_per_s2: [f64; 3],
    }
    #[derive(Serialize)]
    struct Platform {
        position_m: [f64; 3],
        orientation_xyzw: [f64; 4],
        rpy_rad: [f64; 3],
        velocity_m_per_s: [f64; 3],
        rpy_rate_rad_per_s: [f64; 3],
        acceleration_m_per_s2: [f64; 3],
        rpy_acceleration_rad_per_s2: [f64; 3],
        actuator_length_m: [f64; 6],
        state: u32,
        limits: u32,
    }
    #[derive(Serialize)]
    struct Frame {
        version: u32,
        flags: u32,
        tick: u64,
        sim_time_ns: u64,
        wall_time_ns: i64,
        shot_index: u32,
        firing_phase: u32,
        truck: Body,
        launcher: Body,
        platform: Platform,
    }

    fn body(b: &rt_core::frame::BodyKinematics) -> Body {
        Body {
            position_m: b.position_m,
            orientation_xyzw: b.orientation_xyzw,
            velocity_m_per_s: b.velocity_m_per_s,
            angular_velocity_rad_per_s: b.angular_velocity_rad_per_s,
            acceleration_m_per_s2: b.acceleration_m_per_s2,
            angular_acceleration_rad_per_s2: b.angular_acceleration_rad_per_s2,
            specific_force_m_per_s2: b.specific_force_m_per_s2,
        }
    }

    #[test]
    fn the_motion_frame_message_is_the_frame_memory_after_its_header() {
        // Every f64 distinct (and some not representable in fewer bits).
        let mut k = 0.0_f64;
        let mut next = || {
            k += 1.0;
            (k * 0.713).sin() * 10f64.powi((k as i32 % 7) - 3)
        };
        let mut f = MotionFrame {
            flags: 0x55,
            tick: 0x0102_0304_0506_0708,
            sim_time_ns: 42,
            wall_time_ns: -7,
            shot_index: 3,
            firing_phase: 2,
            ..MotionFrame::default()
        };
        for b in [&mut f.truck, &mut f.launcher] {
            for v in b
                .position_m
                .iter_mut()
                .chain(&mut b.orientation_xyzw)
                .chain(&mut b.velocity_m_per_s)
                .chain(&mut b.angular_velocity_rad_per_s)
                .chain(&mut b.acceleration_m_per_s2)
                .chain(&mut b.angular_acceleration_rad_per_s2)
                .chain(&mut b.specific_force_m_per_s2)
            {
                *v = next();
            }
        }
        let p = &mut f.platform;
        for v in p
            .position_m
            .iter_mut()
            .chain(&mut p.orientation_xyzw)
            .chain(&mut p.rpy_rad)
            .chain(&mut p.velocity_m_per_s)
            .chain(&mut p.rpy_rate_rad_per_s)
            .chain(&mut p.acceleration_m_per_s2)
            .chain(&mut p.rpy_acceleration_rad_per_s2)
            .chain(&mut p.actuator_length_m)
        {
            *v = next();
        }
        p.state = 4;
        p.limits = 0x41;
        let msg = Frame {
            version: f.version,
            flags: f.flags,
            tick: f.tick,
            sim_time_ns: f.sim_time_ns,
            wall_time_ns: f.wall_time_ns,
            shot_index: f.shot_index,
            firing_phase: f.firing_phase,
            truck: body(&f.truck),
            launcher: body(&f.launcher),
            platform: Platform {
                position_m: p.position_m,
                orientation_xyzw: p.orientation_xyzw,
                rpy_rad: p.rpy_rad,
                velocity_m_per_s: p.velocity_m_per_s,
                rpy_rate_rad_per_s: p.rpy_rate_rad_per_s,
                acceleration_m_per_s2: p.acceleration_m_per_s2,
                rpy_acceleration_rad_per_s2: p.rpy_acceleration_rad_per_s2,
                actuator_length_m: p.actuator_length_m,
                state: p.state,
                limits: p.limits,
            },
        };
        let mut raw = [0u8; MOTION_FRAME_CDR_LEN];
        motion_frame_cdr(&f, &mut raw);
        assert_eq!(encode(&msg).expect("encodes"), raw.to_vec());
        assert_eq!(motion_frame_of_cdr(&raw), Some(f));
        assert_eq!(motion_frame_of_cdr(&raw[..raw.len() - 1]), None);
        let mut big_endian = raw;
        big_endian[1] = 0;
        assert_eq!(motion_frame_of_cdr(&big_endian), None);
    }

    #[test]
    fn the_motion_frame_message_lists_the_struct_fields() {
        let text = definitions()
            .into_iter()
            .find(|(n, _)| *n == MOTION_FRAME_SCHEMA)
            .map(|(_, t)| t)
            .expect("MotionFrame schema");
        let fields: Vec<&str> = text
            .lines()
            .map(|l| l.split('#').next().unwrap_or("").trim())
            .filter(|l| !l.is_empty() && !l.contains('=') && !l.starts_with("MSG:"))
            .filter_map(|l| l.split_whitespace().nth(1))
            .collect();
        // MotionFrame, then BodyKinematics, then PlatformSetpoint.
        assert_eq!(
            fields,
            [
                "version",
                "flags",
                "tick",
                "sim_time_ns",
                "wall_time_ns",
                "shot_index",
                "firing_phase",
                "truck",
                "launcher",
                "platform",
                "position_m",
                "orientation_xyzw",
                "velocity_m_per_s",
                "angular_velocity_rad_per_s",
                "acceleration_m_per_s2",
                "angular_acceleration_rad_per_s2",
                "specific_force_m_per_s2",
                "position_m",
                "orientation_xyzw",
                "rpy_rad",
                "velocity_m_per_s",
                "rpy_rate_rad_per_s",
                "acceleration_m_per_s2",
                "rpy_acceleration_rad_per_s2",
                "actuator_length_m",
                "state",
                "limits",
            ]
        );
    }
}
