//! `MotionFrame`: what the executive produces every tick.
//!
//! Plain `#[repr(C)]` data of fixed size, so that later bridges can publish it
//! zero-copy and a C or Python twin can map it. Layout, field by field
//! (offsets in bytes, all little-endian on the supported targets):
//!
//! | offset | field | type | meaning |
//! | --- | --- | --- | --- |
//! | 0 | `version` | u32 | layout version, [`MOTION_FRAME_VERSION`] |
//! | 4 | `flags` | u32 | [`flags`] bits |
//! | 8 | `tick` | u64 | tick index k; sim time is k·dt |
//! | 16 | `sim_time_ns` | u64 | k·dt in ns |
//! | 24 | `wall_time_ns` | i64 | system clock (CLOCK_REALTIME) when the tick ran, ns since the Unix epoch; in offline runs a virtual clock |
//! | 32 | `shot_index` | u32 | launches since the last reset |
//! | 36 | `firing_phase` | u32 | model-defined phase code, 0 = no launch force acting |
//! | 40 | `truck` | [`BodyKinematics`] | truck body, at its centre of mass |
//! | 216 | `launcher` | [`BodyKinematics`] | launcher |
//! | 392 | `platform` | [`PlatformSetpoint`] | motion-platform setpoint (232 bytes: position 392, orientation 416, rpy 448, velocity 472, rpy rate 496, acceleration 520, rpy acceleration 544, actuator lengths 568, state 616, limits 620) |
//!
//! Total 624 bytes, alignment 8 (version 2; version 1 ended after `launcher`). Frames follow ROS REP-103: the vehicle frame
//! is fixed at the static equilibrium of the vehicle, x forward, y left, z up;
//! each body frame is FLU and coincides with the vehicle frame at equilibrium.

use iceoryx2_bb_derive_macros::ZeroCopySend;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// Type name under which iceoryx2 peers (the C header, the Python twin in
/// `bridges/python/launchsim_frame.py`) must announce [`MotionFrame`].
pub const MOTION_FRAME_TYPE_NAME: &str = "launchsim_MotionFrame_v2";

/// Layout version of [`MotionFrame`]; bump on any change of fields.
pub const MOTION_FRAME_VERSION: u32 = 2;

/// Bits of [`MotionFrame::flags`].
pub mod flags {
    /// A launch force is acting on the model during this tick.
    pub const LAUNCH_ACTIVE: u32 = 1 << 0;
    /// The model produced a non-finite value; it was reset to rest and the
    /// frame carries the rest state.
    pub const FAULT: u32 = 1 << 1;
    /// This tick ran after its deadline had passed (catch-up).
    pub const LATE: u32 = 1 << 2;
    /// One or more ticks right before this one were dropped.
    pub const AFTER_DROP: u32 = 1 << 3;
    /// The platform safety gate limited the motion in this tick.
    pub const LIMIT_ACTIVE: u32 = 1 << 4;
    /// The platform is parked.
    pub const PARKED: u32 = 1 << 5;
    /// The cueing stage got invalid (non-finite) motion in this tick, or
    /// braked from a state it could not prove safe; the platform is being
    /// held or ramped to neutral; or an output's controller faulted and has
    /// not reported healthy since (`cueing::interlock`).
    pub const PLATFORM_FAULT: u32 = 1 << 6;
    /// The platform is on its planned way down to the park pose (the last
    /// phase of a park or an e-stop): an output to a controller that parks
    /// itself hands over to the controller's own park here.
    pub const DESCENDING: u32 = 1 << 7;
}

/// Platform setpoint from the cueing stage and its safety gate. Pose in the
/// platform base frame (z up, origin at the centre of the base joints); the
/// angular quantities are those of the ZYX Euler angles the gate limits
/// (roll, pitch, yaw and their rates and accelerations).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("launchsim_PlatformSetpoint_v1")]
pub struct PlatformSetpoint {
    /// Platform origin in the base frame, m (neutral height included).
    pub position_m: [f64; 3],
    /// Orientation, unit quaternion (x, y, z, w).
    pub orientation_xyzw: [f64; 4],
    /// Roll, pitch, yaw (ZYX), rad.
    pub rpy_rad: [f64; 3],
    /// Velocity, m/s.
    pub velocity_m_per_s: [f64; 3],
    /// Rates of roll, pitch, yaw, rad/s.
    pub rpy_rate_rad_per_s: [f64; 3],
    /// Acceleration, m/s².
    pub acceleration_m_per_s2: [f64; 3],
    /// Accelerations of roll, pitch, yaw, rad/s².
    pub rpy_acceleration_rad_per_s2: [f64; 3],
    /// Actuator lengths, joint centre to joint centre, m.
    pub actuator_length_m: [f64; 6],
    /// Operating state: 0 parked, 1 engaging, 2 active, 3 parking, 4 e-stop.
    pub state: u32,
    /// Bits 0-5: the gate limited surge, sway, heave, roll, pitch, yaw;
    /// bit 6: the combined-pose or actuator-rate check scaled the step back.
    pub limits: u32,
}

/// Kinematics of one rigid body. Linear quantities are of the body's
/// reference point in the vehicle frame; angular rates and the specific
/// force are in the body frame (what a strapdown IMU on the body reads).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("launchsim_BodyKinematics_v1")]
pub struct BodyKinematics {
    /// Displacement from static equilibrium, vehicle frame, m.
    pub position_m: [f64; 3],
    /// Orientation of the body frame in the vehicle frame, unit quaternion (x, y, z, w).
    pub orientation_xyzw: [f64; 4],
    /// Velocity, vehicle frame, m/s.
    pub velocity_m_per_s: [f64; 3],
    /// Angular velocity, body frame, rad/s.
    pub angular_velocity_rad_per_s: [f64; 3],
    /// Acceleration, vehicle frame, m/s².
    pub acceleration_m_per_s2: [f64; 3],
    /// Angular acceleration, body frame, rad/s².
    pub angular_acceleration_rad_per_s2: [f64; 3],
    /// Specific force (acceleration minus gravity), body frame, m/s²:
    /// (0, 0, +g) at rest.
    pub specific_force_m_per_s2: [f64; 3],
}

/// One tick's output. See the module documentation for the layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("launchsim_MotionFrame_v2")]
pub struct MotionFrame {
    /// Layout version, [`MOTION_FRAME_VERSION`].
    pub version: u32,
    /// [`flags`] bits.
    pub flags: u32,
    /// Tick index.
    pub tick: u64,
    /// Sim time, `tick * dt_ns`, ns.
    pub sim_time_ns: u64,
    /// System clock when the tick ran, ns since the Unix epoch (virtual in offline runs).
    pub wall_time_ns: i64,
    /// Launches since the last reset.
    pub shot_index: u32,
    /// Model-defined firing phase, 0 = no launch force acting.
    pub firing_phase: u32,
    /// Truck body at its centre of mass.
    pub truck: BodyKinematics,
    /// Launcher.
    pub launcher: BodyKinematics,
    /// Motion-platform setpoint (all zero when the run has no platform).
    pub platform: PlatformSetpoint,
}

impl Default for MotionFrame {
    fn default() -> Self {
        Self {
            version: MOTION_FRAME_VERSION,
            flags: 0,
            tick: 0,
            sim_time_ns: 0,
            wall_time_ns: 0,
            shot_index: 0,
            firing_phase: 0,
            truck: BodyKinematics::at_rest(),
            launcher: BodyKinematics::at_rest(),
            platform: PlatformSetpoint::default(),
        }
    }
}

/// Standard gravity, m/s² (ISO 80000-3).
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;

impl BodyKinematics {
    /// The body at rest at equilibrium: identity orientation, specific force (0, 0, g).
    pub fn at_rest() -> Self {
        Self {
            orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
            specific_force_m_per_s2: [0.0, 0.0, STANDARD_GRAVITY_M_PER_S2],
            ..Self::default()
        }
    }

    /// Kinematics of a body that heaves along z and pitches about y only (a
    /// planar half-car model): heave `z`, pitch `theta` (REP-103, positive
    /// nose down) and their first and second derivatives.
    pub fn from_heave_pitch(z: [f64; 3], theta: [f64; 3]) -> Self {
        let [z, zd, zdd] = z;
        let [th, thd, thdd] = theta;
        let (s, c) = th.sin_cos();
        let (sh, ch) = (0.5 * th).sin_cos();
        let up = zdd + STANDARD_GRAVITY_M_PER_S2;
        Self {
            position_m: [0.0, 0.0, z],
            orientation_xyzw: [0.0, sh, 0.0, ch],
            velocity_m_per_s: [0.0, 0.0, zd],
            angular_velocity_rad_per_s: [0.0, thd, 0.0],
            acceleration_m_per_s2: [0.0, 0.0, zdd],
            angular_acceleration_rad_per_s2: [0.0, thdd, 0.0],
            // R_y(θ)ᵀ · (a − g) with a = (0, 0, zdd), g = (0, 0, −g0).
            specific_force_m_per_s2: [-s * up, 0.0, c * up],
        }
    }

    /// Every value finite.
    pub fn is_finite(&self) -> bool {
        self.position_m.iter().all(|v| v.is_finite())
            && self.orientation_xyzw.iter().all(|v| v.is_finite())
            && self.velocity_m_per_s.iter().all(|v| v.is_finite())
            && self
                .angular_velocity_rad_per_s
                .iter()
                .all(|v| v.is_finite())
            && self.acceleration_m_per_s2.iter().all(|v| v.is_finite())
            && self
                .angular_acceleration_rad_per_s2
                .iter()
                .all(|v| v.is_finite())
            && self.specific_force_m_per_s2.iter().all(|v| v.is_finite())
    }

    /// Pitch angle about y recovered from the quaternion, rad.
    pub fn pitch_rad(&self) -> f64 {
        let [_, y, _, w] = self.orientation_xyzw;
        2.0 * y.atan2(w)
    }
}

impl MotionFrame {
    /// The frame's bytes with `wall_time_ns` zeroed: what must be equal, bit
    /// for bit, between a paced run and its offline re-simulation.
    pub fn deterministic_bytes(&self) -> [u8; std::mem::size_of::<MotionFrame>()] {
        let mut f = *self;
        f.wall_time_ns = 0;
        // Only the model's output, the tick header and the LATE/AFTER_DROP
        // pacing flags differ in meaning between runs; pacing flags are
        // masked because they describe when the tick ran, not what it computed.
        f.flags &= !(flags::LATE | flags::AFTER_DROP);
        // SAFETY: MotionFrame is repr(C), Copy, made only of u32/u64/i64/f64
        // fields laid out without padding (checked by a test), so every byte
        // is initialised.
        unsafe { std::mem::transmute::<MotionFrame, [u8; std::mem::size_of::<MotionFrame>()]>(f) }
    }
}

impl MotionFrame {
    /// The first field in which `self` and `other` differ, compared as
    /// [`MotionFrame::deterministic_bytes`] does (bits; `wall_time_ns` and the
    /// pacing flags excluded), with both values: for reports of re-simulation.
    pub fn first_difference(&self, other: &MotionFrame) -> Option<String> {
        let pacing = flags::LATE | flags::AFTER_DROP;
        let ints: [(&str, u64, u64); 6] = [
            ("version", self.version as u64, other.version as u64),
            (
                "flags",
                (self.flags & !pacing) as u64,
                (other.flags & !pacing) as u64,
            ),
            ("tick", self.tick, other.tick),
            ("sim_time_ns", self.sim_time_ns, other.sim_time_ns),
            (
                "shot_index",
                self.shot_index as u64,
                other.shot_index as u64,
            ),
            (
                "firing_phase",
                self.firing_phase as u64,
                other.firing_phase as u64,
            ),
        ];
        for (name, a, b) in ints {
            if a != b {
                return Some(format!("{name}: {a} vs {b}"));
            }
        }
        for (body, a, b) in [
            ("truck", &self.truck, &other.truck),
            ("launcher", &self.launcher, &other.launcher),
        ] {
            let fields: [(&str, &[f64], &[f64]); 7] = [
                ("position_m", &a.position_m, &b.position_m),
                ("orientation_xyzw", &a.orientation_xyzw, &b.orientation_xyzw),
                ("velocity_m_per_s", &a.velocity_m_per_s, &b.velocity_m_per_s),
                (
                    "angular_velocity_rad_per_s",
                    &a.angular_velocity_rad_per_s,
                    &b.angular_velocity_rad_per_s,
                ),
                (
                    "acceleration_m_per_s2",
                    &a.acceleration_m_per_s2,
                    &b.acceleration_m_per_s2,
                ),
                (
                    "angular_acceleration_rad_per_s2",
                    &a.angular_acceleration_rad_per_s2,
                    &b.angular_acceleration_rad_per_s2,
                ),
                (
                    "specific_force_m_per_s2",
                    &a.specific_force_m_per_s2,
                    &b.specific_force_m_per_s2,
                ),
            ];
            for (name, x, y) in fields {
                for (i, (u, v)) in x.iter().zip(y).enumerate() {
                    if u.to_bits() != v.to_bits() {
                        return Some(format!("{body}.{name}[{i}]: {u:e} vs {v:e}"));
                    }
                }
            }
        }
        let (a, b) = (&self.platform, &other.platform);
        let fields: [(&str, &[f64], &[f64]); 8] = [
            ("position_m", &a.position_m, &b.position_m),
            ("orientation_xyzw", &a.orientation_xyzw, &b.orientation_xyzw),
            ("rpy_rad", &a.rpy_rad, &b.rpy_rad),
            ("velocity_m_per_s", &a.velocity_m_per_s, &b.velocity_m_per_s),
            (
                "rpy_rate_rad_per_s",
                &a.rpy_rate_rad_per_s,
                &b.rpy_rate_rad_per_s,
            ),
            (
                "acceleration_m_per_s2",
                &a.acceleration_m_per_s2,
                &b.acceleration_m_per_s2,
            ),
            (
                "rpy_acceleration_rad_per_s2",
                &a.rpy_acceleration_rad_per_s2,
                &b.rpy_acceleration_rad_per_s2,
            ),
            (
                "actuator_length_m",
                &a.actuator_length_m,
                &b.actuator_length_m,
            ),
        ];
        for (name, x, y) in fields {
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                if u.to_bits() != v.to_bits() {
                    return Some(format!("platform.{name}[{i}]: {u:e} vs {v:e}"));
                }
            }
        }
        for (name, u, v) in [("state", a.state, b.state), ("limits", a.limits, b.limits)] {
            if u != v {
                return Some(format!("platform.{name}: {u} vs {v}"));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{align_of, offset_of, size_of};

    #[test]
    fn layout_matches_the_documented_table() {
        assert_eq!(size_of::<BodyKinematics>(), 176);
        assert_eq!(offset_of!(MotionFrame, version), 0);
        assert_eq!(offset_of!(MotionFrame, flags), 4);
        assert_eq!(offset_of!(MotionFrame, tick), 8);
        assert_eq!(offset_of!(MotionFrame, sim_time_ns), 16);
        assert_eq!(offset_of!(MotionFrame, wall_time_ns), 24);
        assert_eq!(offset_of!(MotionFrame, shot_index), 32);
        assert_eq!(offset_of!(MotionFrame, firing_phase), 36);
        assert_eq!(offset_of!(MotionFrame, truck), 40);
        assert_eq!(offset_of!(MotionFrame, launcher), 216);
        assert_eq!(offset_of!(MotionFrame, platform), 392);
        assert_eq!(size_of::<PlatformSetpoint>(), 232);
        let p = 392;
        assert_eq!(p + offset_of!(PlatformSetpoint, orientation_xyzw), 416);
        assert_eq!(p + offset_of!(PlatformSetpoint, rpy_rad), 448);
        assert_eq!(p + offset_of!(PlatformSetpoint, velocity_m_per_s), 472);
        assert_eq!(p + offset_of!(PlatformSetpoint, rpy_rate_rad_per_s), 496);
        assert_eq!(p + offset_of!(PlatformSetpoint, acceleration_m_per_s2), 520);
        assert_eq!(
            p + offset_of!(PlatformSetpoint, rpy_acceleration_rad_per_s2),
            544
        );
        assert_eq!(p + offset_of!(PlatformSetpoint, actuator_length_m), 568);
        assert_eq!(p + offset_of!(PlatformSetpoint, state), 616);
        assert_eq!(p + offset_of!(PlatformSetpoint, limits), 620);
        assert_eq!(size_of::<MotionFrame>(), 624);
        assert_eq!(align_of::<MotionFrame>(), 8);
    }

    #[test]
    fn iceoryx2_type_name_is_the_documented_one() {
        // SAFETY: type_name only returns a static string.
        assert_eq!(unsafe { MotionFrame::type_name() }, MOTION_FRAME_TYPE_NAME);
    }

    #[test]
    fn the_first_difference_is_named() {
        let a = MotionFrame::default();
        let mut b = a;
        assert_eq!(a.first_difference(&b), None);
        b.wall_time_ns = 5;
        b.flags = flags::LATE;
        assert_eq!(
            a.first_difference(&b),
            None,
            "stamps and pacing flags do not count"
        );
        b.launcher.acceleration_m_per_s2[2] = 1.5;
        assert_eq!(
            a.first_difference(&b).as_deref(),
            Some("launcher.acceleration_m_per_s2[2]: 0e0 vs 1.5e0")
        );
    }

    #[test]
    fn rest_reads_plus_one_g_upwards() {
        let b = BodyKinematics::from_heave_pitch([0.0; 3], [0.0; 3]);
        assert_eq!(b, BodyKinematics::at_rest());
    }

    #[test]
    fn pitched_body_sees_gravity_along_minus_x_for_nose_down() {
        let b = BodyKinematics::from_heave_pitch([0.0; 3], [0.1, 0.0, 0.0]);
        assert!(b.specific_force_m_per_s2[0] < 0.0);
        assert!((b.pitch_rad() - 0.1).abs() < 1e-15);
    }
}
