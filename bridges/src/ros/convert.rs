//! Conversions between launchsim's records and the ROS 2 messages: the
//! per-body `Imu`, `AccelStamped`, `TwistStamped`, the platform setpoints
//! (`PoseStamped`, `TwistStamped`, `AccelStamped`, `Float64MultiArray`), and
//! the launchsim_msgs command and event.

use rt_core::frame::{BodyKinematics, PlatformSetpoint};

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

/// The platform's pose setpoint, in the platform base frame.
pub fn platform_pose_of(p: &PlatformSetpoint, stamp: Time, frame_id: &str) -> PoseStamped {
    let [x, y, z] = p.position_m;
    let [qx, qy, qz, qw] = p.orientation_xyzw;
    PoseStamped {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        pose: Pose {
            position: Point { x, y, z },
            orientation: Quaternion {
                x: qx,
                y: qy,
                z: qz,
                w: qw,
            },
        },
    }
}

/// Angular velocity and acceleration in the base frame of the ZYX Euler
/// angles `rpy` moving at `rate` with `acc`:
/// `ω = ψ̇ ẑ + θ̇ Rz ŷ + φ̇ Rz Ry x̂` and its time derivative.
pub fn euler_to_angular(rpy: [f64; 3], rate: [f64; 3], acc: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let [_, th, ps] = rpy;
    let [dph, dth, dps] = rate;
    let [aph, ath, aps] = acc;
    let (st, ct) = th.sin_cos();
    let (sp, cp) = ps.sin_cos();
    let w = [
        cp * ct * dph - sp * dth,
        sp * ct * dph + cp * dth,
        dps - st * dph,
    ];
    let a = [
        cp * ct * aph - sp * ath + (-sp * dps * ct - cp * st * dth) * dph - cp * dps * dth,
        sp * ct * aph + cp * ath + (cp * dps * ct - sp * st * dth) * dph - sp * dps * dth,
        aps - st * aph - ct * dth * dph,
    ];
    (w, a)
}

/// The platform's twist setpoint, base frame (angular: the angular
/// velocity of the Euler-angle rates).
pub fn platform_twist_of(p: &PlatformSetpoint, stamp: Time, frame_id: &str) -> TwistStamped {
    let (w, _) = euler_to_angular(
        p.rpy_rad,
        p.rpy_rate_rad_per_s,
        p.rpy_acceleration_rad_per_s2,
    );
    TwistStamped {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        twist: Twist {
            linear: p.velocity_m_per_s.into(),
            angular: w.into(),
        },
    }
}

/// The platform's acceleration setpoint, base frame.
pub fn platform_accel_of(p: &PlatformSetpoint, stamp: Time, frame_id: &str) -> AccelStamped {
    let (_, a) = euler_to_angular(
        p.rpy_rad,
        p.rpy_rate_rad_per_s,
        p.rpy_acceleration_rad_per_s2,
    );
    AccelStamped {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        accel: Accel {
            linear: p.acceleration_m_per_s2.into(),
            angular: a.into(),
        },
    }
}

/// The six actuator lengths as a `forward_command_controller` command.
pub fn actuator_command_of(p: &PlatformSetpoint) -> Float64MultiArray {
    Float64MultiArray {
        layout: MultiArrayLayout {
            dim: vec![MultiArrayDimension {
                label: "actuators".into(),
                size: 6,
                stride: 6,
            }],
            data_offset: 0,
        },
        data: p.actuator_length_m.to_vec(),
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
        tube: e.tube,
        offset_ns: e.offset_ns,
        elevation_rad: e.elevation_rad,
        traverse_rad: e.traverse_rad,
        range_m: e.range_m,
        deviation_m: e.deviation_m,
        time_of_flight_s: e.time_of_flight_s,
        muzzle_velocity_m_s: e.muzzle_velocity_m_s,
        peak_pressure_pa: e.peak_pressure_pa,
        time_in_bore_s: e.time_in_bore_s,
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
        tube: e.tube,
        offset_ns: e.offset_ns,
        elevation_rad: e.elevation_rad,
        traverse_rad: e.traverse_rad,
        range_m: e.range_m,
        deviation_m: e.deviation_m,
        time_of_flight_s: e.time_of_flight_s,
        muzzle_velocity_m_s: e.muzzle_velocity_m_s,
        peak_pressure_pa: e.peak_pressure_pa,
        time_in_bore_s: e.time_in_bore_s,
        ..EventRecord::default()
    };
    r.set_text(&e.text);
    r
}

#[cfg(test)]
mod platform_tests {
    use super::*;

    #[test]
    fn euler_rates_map_to_the_angular_velocity_and_its_derivative() {
        // Compare with finite differences of the rotation R(t).
        let rot = |r: [f64; 3]| rt_core::cueing::geometry::rotation(r[0], r[1], r[2]);
        let at = |t: f64| {
            [
                0.1 + 0.3 * t + 0.2 * t * t,
                -0.2 + 0.1 * t - 0.4 * t * t,
                0.3 - 0.2 * t + 0.3 * t * t,
            ]
        };
        let t = 0.4;
        let h = 1e-6;
        let r = at(t);
        let rate = [0.3 + 0.4 * t, 0.1 - 0.8 * t, -0.2 + 0.6 * t];
        let acc = [0.4, -0.8, 0.6];
        // ω× = Ṙ Rᵀ
        let omega = |t: f64| {
            let (a, b) = (rot(at(t + h)), rot(at(t - h)));
            let m = rot(at(t));
            let mut w = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        w[i][j] += (a[i][k] - b[i][k]) / (2.0 * h) * m[j][k];
                    }
                }
            }
            [w[2][1], w[0][2], w[1][0]]
        };
        let (w, a) = euler_to_angular(r, rate, acc);
        let w_fd = omega(t);
        for i in 0..3 {
            assert!(
                (w[i] - w_fd[i]).abs() < 1e-7,
                "ω[{i}] {} vs {}",
                w[i],
                w_fd[i]
            );
        }
        let (wp, wm) = (omega(t + 1e-4), omega(t - 1e-4));
        for i in 0..3 {
            let fd = (wp[i] - wm[i]) / 2e-4;
            assert!((a[i] - fd).abs() < 1e-4, "ω̇[{i}] {} vs {fd}", a[i]);
        }
    }

    #[test]
    fn rotation_about_y_turns_x_towards_minus_z() {
        let th: f64 = 0.3;
        let q = [0.0, (th / 2.0).sin(), 0.0, (th / 2.0).cos()];
        let v = rotate(q, [1.0, 0.0, 0.0]);
        assert!(
            (v[0] - th.cos()).abs() < 1e-15 && (v[2] + th.sin()).abs() < 1e-15,
            "{v:?}"
        );
        assert_eq!(rotate(q, [0.0, 2.0, 0.0]), [0.0, 2.0, 0.0]);
    }
}

#[cfg(test)]
mod event_tests {
    use super::*;
    use crate::wire::event_kind;

    fn impact_record() -> EventRecord {
        let mut r = EventRecord {
            kind: event_kind::ROUND_IMPACT,
            seq: 41,
            tick: 1234,
            sim_time_ns: 1_234_000_000,
            wall_time_ns: 1_700_000_000_123_456_789,
            sender: 5,
            request_id: 6,
            command_kind: crate::wire::command_kind::FIRE,
            shot: 17,
            shots: 1,
            tube: 3,
            offset_ns: 412_345,
            elevation_rad: 0.71,
            traverse_rad: -0.12,
            range_m: 1520.5,
            deviation_m: -3.25,
            time_of_flight_s: 9.5,
            muzzle_velocity_m_s: 185.5,
            peak_pressure_pa: 2.5e8,
            time_in_bore_s: 0.0021,
            ..EventRecord::default()
        };
        r.set_text("round 17 (tube 3): range 1520.5 m, 3.2 m left, 9.5 s flight");
        r
    }

    #[test]
    fn a_round_event_s_exit_offset_and_in_bore_values_reach_the_message() {
        let r = impact_record();
        let m = launch_event_of(&r);
        assert_eq!(m.offset_ns, 412_345);
        assert_eq!(m.muzzle_velocity_m_s.to_bits(), 185.5f64.to_bits());
        assert_eq!(m.peak_pressure_pa.to_bits(), 2.5e8f64.to_bits());
        assert_eq!(m.time_in_bore_s.to_bits(), 0.0021f64.to_bits());
        assert_eq!(
            (m.range_m, m.deviation_m, m.time_of_flight_s),
            (1520.5, -3.25, 9.5)
        );
        // Replay turns the message back into the same record.
        assert_eq!(record_of_event(&m), r);
    }

    #[test]
    fn a_round_event_message_survives_cdr() {
        let m = launch_event_of(&impact_record());
        let bytes = crate::ros::schema::encode(&m).expect("encodes");
        let (back, _) =
            cdr_encoding::from_bytes::<LaunchEvent, byteorder::LittleEndian>(&bytes[4..])
                .expect("decodes");
        assert_eq!(back, m);
    }
}
