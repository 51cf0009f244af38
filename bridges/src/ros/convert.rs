//! Conversions between launchsim's records and the ROS 2 messages: the
//! per-body `Imu`, `AccelStamped`, `TwistStamped`, and the launchsim_msgs
//! command and event.

use rt_core::frame::BodyKinematics;

use crate::wire::{CommandRecord, EventRecord};

use super::msgs::*;

/// Rotates `v` by the unit quaternion `q` (x, y, z, w).
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [x, y, z, w] = q;
    let u = [x, y, z];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    // v' = v + 2w(u×v) + 2u×(u×v)
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [
        v[0] + w * t[0] + ut[0],
        v[1] + w * t[1] + ut[1],
        v[2] + w * t[2] + ut[2],
    ]
}

/// The `Imu` message of one body.
pub fn imu_of(b: &BodyKinematics, stamp: Time, frame_id: &str) -> Imu {
    let [x, y, z, w] = b.orientation_xyzw;
    Imu {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        orientation: Quaternion { x, y, z, w },
        orientation_covariance: [0.0; 9],
        angular_velocity: b.angular_velocity_rad_per_s.into(),
        angular_velocity_covariance: [0.0; 9],
        linear_acceleration: b.specific_force_m_per_s2.into(),
        linear_acceleration_covariance: [0.0; 9],
    }
}

/// `AccelStamped` of one body, in the vehicle frame.
pub fn accel_of(b: &BodyKinematics, stamp: Time, frame_id: &str) -> AccelStamped {
    AccelStamped {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        accel: Accel {
            linear: b.acceleration_m_per_s2.into(),
            angular: rotate(b.orientation_xyzw, b.angular_acceleration_rad_per_s2).into(),
        },
    }
}

/// `TwistStamped` of one body, in the vehicle frame.
pub fn twist_of(b: &BodyKinematics, stamp: Time, frame_id: &str) -> TwistStamped {
    TwistStamped {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        twist: Twist {
            linear: b.velocity_m_per_s.into(),
            angular: rotate(b.orientation_xyzw, b.angular_velocity_rad_per_s).into(),
        },
    }
}

/// The `LaunchEvent` of an event record.
pub fn launch_event_of(e: &EventRecord) -> LaunchEvent {
    LaunchEvent {
        header: Header {
            stamp: Time::from_ns(e.wall_time_ns),
            frame_id: String::new(),
        },
        seq: e.seq,
        kind: e.kind as u8,
        tick: e.tick,
        sim_time_ns: e.sim_time_ns,
        sender: e.sender,
        request_id: e.request_id,
        command_kind: e.command_kind as u8,
        reason: e.reason,
        count: e.count,
        shot: e.shot,
        shots: e.shots,
        text: e.text(),
    }
}

/// The command record of a `LaunchCommand`.
pub fn record_of(c: &LaunchCommand, sender: u64) -> CommandRecord {
    let mut r = CommandRecord::new(
        c.kind as u32,
        sender,
        c.request_id,
        c.timing as u32,
        c.time_ns,
    );
    if c.has_elevation {
        r.flags |= crate::wire::command_flags::HAS_ELEVATION;
        r.elevation_rad = c.elevation_rad;
    }
    if c.program.len() > crate::wire::PROGRAM_NAME_LEN - 1 {
        // Too long to be any profile's program: keep it unknown, not truncated to a known one.
        r.set_program_name("<name too long>");
    } else {
        r.set_program_name(&c.program);
    }
    if c.shot_offsets_ns.len() > crate::wire::MAX_PROGRAM_SHOTS {
        r.shot_count = c.shot_offsets_ns.len().min(u32::MAX as usize) as u32;
    } else {
        r.shot_count = c.shot_offsets_ns.len() as u32;
        r.shot_offsets_ns[..c.shot_offsets_ns.len()].copy_from_slice(&c.shot_offsets_ns);
    }
    r
}

/// The event record of a recorded `LaunchEvent` (for replay), sequence
/// number and stamps as recorded.
pub fn record_of_event(e: &LaunchEvent) -> EventRecord {
    let mut r = EventRecord {
        kind: e.kind as u32,
        seq: e.seq,
        tick: e.tick,
        sim_time_ns: e.sim_time_ns,
        wall_time_ns: e.header.stamp.sec as i64 * 1_000_000_000 + e.header.stamp.nanosec as i64,
        sender: e.sender,
        request_id: e.request_id,
        command_kind: e.command_kind as u32,
        reason: e.reason,
        count: e.count,
        shot: e.shot,
        shots: e.shots,
        ..EventRecord::default()
    };
    r.set_text(&e.text);
    r
}
