//! ROS 2 messages as serde structs in `.msg` field order (RustDDS serialises
//! them as CDR, as rmw does): the standard ones launchsim publishes and the
//! two of the `launchsim_msgs` interface package (`ros2/launchsim_msgs/`).

use serde::{Deserialize, Serialize};

use ros2_client::Message;

/// `builtin_interfaces/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds since the Unix epoch.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// From ns since the Unix epoch (floor division, so negative times work).
    pub fn from_ns(ns: i64) -> Self {
        Self {
            sec: ns.div_euclid(1_000_000_000) as i32,
            nanosec: ns.rem_euclid(1_000_000_000) as u32,
        }
    }
}

/// `std_msgs/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Stamp.
    pub stamp: Time,
    /// Frame id.
    pub frame_id: String,
}

/// `geometry_msgs/Vector3`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Self { x, y, z }
    }
}

/// `geometry_msgs/Quaternion`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// `geometry_msgs/Point`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/PoseStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Header; `frame_id` is the platform base frame.
    pub header: Header,
    /// Pose of the platform top in it.
    pub pose: Pose,
}
impl Message for PoseStamped {}

/// `std_msgs/MultiArrayDimension`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayDimension {
    /// Label.
    pub label: String,
    /// Size.
    pub size: u32,
    /// Stride.
    pub stride: u32,
}

/// `std_msgs/MultiArrayLayout`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayLayout {
    /// Dimensions.
    pub dim: Vec<MultiArrayDimension>,
    /// Offset of the first element.
    pub data_offset: u32,
}

/// `std_msgs/Float64MultiArray`: what ros2_control's
/// `forward_command_controller` takes on `~/commands`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64MultiArray {
    /// Layout (one dimension `actuators` of 6).
    pub layout: MultiArrayLayout,
    /// Values.
    pub data: Vec<f64>,
}
impl Message for Float64MultiArray {}

/// `sensor_msgs/Imu`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Imu {
    /// Header; `frame_id` is the body frame.
    pub header: Header,
    /// Orientation of the body frame in the vehicle frame.
    pub orientation: Quaternion,
    /// Row-major 3×3; all zero: not estimated (the values are exact model output).
    pub orientation_covariance: [f64; 9],
    /// Body frame, rad/s.
    pub angular_velocity: Vector3,
    /// As above.
    pub angular_velocity_covariance: [f64; 9],
    /// Specific force, body frame, m/s² (+g up at rest, as an IMU reads).
    pub linear_acceleration: Vector3,
    /// As above.
    pub linear_acceleration_covariance: [f64; 9],
}
impl Message for Imu {}

/// `geometry_msgs/Accel`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Accel {
    /// m/s².
    pub linear: Vector3,
    /// rad/s².
    pub angular: Vector3,
}

/// `geometry_msgs/AccelStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AccelStamped {
    /// Header; `frame_id` is the vehicle frame.
    pub header: Header,
    /// Accelerations.
    pub accel: Accel,
}
impl Message for AccelStamped {}

/// `geometry_msgs/Twist`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// m/s.
    pub linear: Vector3,
    /// rad/s.
    pub angular: Vector3,
}

/// `geometry_msgs/TwistStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Header; `frame_id` is the vehicle frame.
    pub header: Header,
    /// Velocities.
    pub twist: Twist,
}
impl Message for TwistStamped {}

/// `diagnostic_msgs/KeyValue`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `diagnostic_msgs/DiagnosticStatus`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// OK = 0, WARN = 1, ERROR = 2, STALE = 3.
    pub level: u8,
    /// Name.
    pub name: String,
    /// Summary.
    pub message: String,
    /// Hardware id.
    pub hardware_id: String,
    /// Values.
    pub values: Vec<KeyValue>,
}

/// `diagnostic_msgs/DiagnosticArray`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Header.
    pub header: Header,
    /// Statuses.
    pub status: Vec<DiagnosticStatus>,
}
impl Message for DiagnosticArray {}

/// `std_srvs/Trigger` request (empty: the one member rosidl adds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TriggerRequest {
    /// Always 0.
    pub structure_needs_at_least_one_member: u8,
}
impl Message for TriggerRequest {}

/// `std_srvs/Trigger` response.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Whether the command was acknowledged by the loop.
    pub success: bool,
    /// What happened, or why not.
    pub message: String,
}
impl Message for TriggerResponse {}

/// `launchsim_msgs/SetIsolation` request (see
/// `ros2/launchsim_msgs/srv/SetIsolation.srv`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SetIsolationRequest {
    /// `passive`, `active` or `off-faulted`.
    pub mode: String,
    /// Whether `gains` replaces the gains in force.
    pub set_gains: bool,
    /// `k_s1` front, `k_s1` rear, `k_s2` front, `k_s2` rear.
    pub gains: [f64; 4],
}
impl Message for SetIsolationRequest {}

/// `launchsim_msgs/SetIsolation` response.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SetIsolationResponse {
    /// Whether the loop applied it.
    pub success: bool,
    /// What happened, or why not.
    pub message: String,
}
impl Message for SetIsolationResponse {}

/// `launchsim_msgs/LaunchCommand` (see `ros2/launchsim_msgs/msg/LaunchCommand.msg`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LaunchCommand {
    /// Sender-chosen id, echoed in the events.
    pub request_id: u64,
    /// FIRE 1, ABORT 2, RESET 3, PROGRAM 4.
    pub kind: u8,
    /// NOW 0, AT 1, AFTER 2.
    pub timing: u8,
    /// Sim time (AT) or delay (AFTER), ns.
    pub time_ns: i64,
    /// Whether `elevation_rad` is set.
    pub has_elevation: bool,
    /// Launcher elevation the sender fires at, rad.
    pub elevation_rad: f64,
    /// Named program of the profile (PROGRAM).
    pub program: String,
    /// Inline program: shot times from its start, ns (PROGRAM, `program` empty).
    pub shot_offsets_ns: Vec<i64>,
}
impl Message for LaunchCommand {}

/// `launchsim_msgs/LaunchEvent` (see `ros2/launchsim_msgs/msg/LaunchEvent.msg`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LaunchEvent {
    /// Stamp = when the driver published it.
    pub header: Header,
    /// 1, 2, 3, … per driver run.
    pub seq: u64,
    /// Event kind (constants in the .msg).
    pub kind: u8,
    /// Tick.
    pub tick: u64,
    /// Sim time of the tick, ns.
    pub sim_time_ns: u64,
    /// Sender of the command (0: the driver; the ROS bridge's own ids otherwise).
    pub sender: u64,
    /// Request id of the command.
    pub request_id: u64,
    /// Command kind.
    pub command_kind: u8,
    /// Reason (rejections), state (state events), fault kind (faults).
    pub reason: u32,
    /// Dropped ticks, flood rejections.
    pub count: u64,
    /// Shot within the program.
    pub shot: u32,
    /// Shots in the program.
    pub shots: u32,
    /// Round events: the tube.
    pub tube: u32,
    /// Round events: when in the tick the round left, ns after its start.
    pub offset_ns: u32,
    /// Round events: the tube's elevation at exit, rad.
    pub elevation_rad: f64,
    /// Round events: the tube's traverse at exit, rad.
    pub traverse_rad: f64,
    /// `ROUND_IMPACT`: range, m.
    pub range_m: f64,
    /// `ROUND_IMPACT`: deviation, m, positive right.
    pub deviation_m: f64,
    /// `ROUND_IMPACT`: time of flight, s.
    pub time_of_flight_s: f64,
    /// Round events: the round's speed relative to the barrel at exit, m/s (0: not computed).
    pub muzzle_velocity_m_s: f64,
    /// Round events: peak chamber pressure of the shot, Pa (0: none).
    pub peak_pressure_pa: f64,
    /// Round events: ignition to exit, s (0: not modelled).
    pub time_in_bore_s: f64,
    /// Description.
    pub text: String,
}
impl Message for LaunchEvent {}

/// `LaunchEvent` as recordings of EventRecord v2 hold it: the same fields
/// without `offset_ns` and the in-bore values (`muzzle_velocity_m_s`,
/// `peak_pressure_pa`, `time_in_bore_s`). For reading them (it serializes
/// too, so that tests can make one).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LaunchEventV2 {
    /// Stamp.
    pub header: Header,
    /// Sequence number.
    pub seq: u64,
    /// Kind.
    pub kind: u8,
    /// Tick.
    pub tick: u64,
    /// Sim time, ns.
    pub sim_time_ns: u64,
    /// Sender.
    pub sender: u64,
    /// Request id.
    pub request_id: u64,
    /// Command kind.
    pub command_kind: u8,
    /// Reason.
    pub reason: u32,
    /// Count.
    pub count: u64,
    /// Shot.
    pub shot: u32,
    /// Shots.
    pub shots: u32,
    /// Tube.
    pub tube: u32,
    /// Elevation at exit, rad.
    pub elevation_rad: f64,
    /// Traverse at exit, rad.
    pub traverse_rad: f64,
    /// Range, m.
    pub range_m: f64,
    /// Deviation, m.
    pub deviation_m: f64,
    /// Time of flight, s.
    pub time_of_flight_s: f64,
    /// Description.
    pub text: String,
}

impl From<LaunchEventV2> for LaunchEvent {
    fn from(e: LaunchEventV2) -> Self {
        Self {
            header: e.header,
            seq: e.seq,
            kind: e.kind,
            tick: e.tick,
            sim_time_ns: e.sim_time_ns,
            sender: e.sender,
            request_id: e.request_id,
            command_kind: e.command_kind,
            reason: e.reason,
            count: e.count,
            shot: e.shot,
            shots: e.shots,
            tube: e.tube,
            elevation_rad: e.elevation_rad,
            traverse_rad: e.traverse_rad,
            range_m: e.range_m,
            deviation_m: e.deviation_m,
            time_of_flight_s: e.time_of_flight_s,
            text: e.text,
            ..Self::default()
        }
    }
}

/// `LaunchEvent` as recordings before the round events (EventRecord v1)
/// hold it: the same fields without `tube` … `time_in_bore_s`. Read only.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct LaunchEventV1 {
    /// Stamp.
    pub header: Header,
    /// Sequence number.
    pub seq: u64,
    /// Kind.
    pub kind: u8,
    /// Tick.
    pub tick: u64,
    /// Sim time, ns.
    pub sim_time_ns: u64,
    /// Sender.
    pub sender: u64,
    /// Request id.
    pub request_id: u64,
    /// Command kind.
    pub command_kind: u8,
    /// Reason.
    pub reason: u32,
    /// Count.
    pub count: u64,
    /// Shot.
    pub shot: u32,
    /// Shots.
    pub shots: u32,
    /// Description.
    pub text: String,
}

impl From<LaunchEventV1> for LaunchEvent {
    fn from(e: LaunchEventV1) -> Self {
        Self {
            header: e.header,
            seq: e.seq,
            kind: e.kind,
            tick: e.tick,
            sim_time_ns: e.sim_time_ns,
            sender: e.sender,
            request_id: e.request_id,
            command_kind: e.command_kind,
            reason: e.reason,
            count: e.count,
            shot: e.shot,
            shots: e.shots,
            text: e.text,
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deserializer that only takes the field names a struct asks for.
    struct FieldNames<'a>(&'a mut &'static [&'static str]);

    impl<'de> serde::Deserializer<'de> for FieldNames<'_> {
        type Error = serde::de::value::Error;
        fn deserialize_any<V: serde::de::Visitor<'de>>(
            self,
            _: V,
        ) -> Result<V::Value, Self::Error> {
            Err(serde::de::Error::custom("a struct only"))
        }
        fn deserialize_struct<V: serde::de::Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Self::Error> {
            *self.0 = fields;
            Err(serde::de::Error::custom("names taken"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }

    fn serde_fields<T: for<'de> Deserialize<'de>>() -> Vec<&'static str> {
        let mut names: &'static [&'static str] = &[];
        assert!(T::deserialize(FieldNames(&mut names)).is_err());
        names.to_vec()
    }

    #[test]
    fn launch_event_has_the_fields_of_the_msg_file_in_its_order() {
        let msg: Vec<&str> = include_str!("../../../ros2/launchsim_msgs/msg/LaunchEvent.msg")
            .lines()
            .map(|l| l.split('#').next().unwrap_or("").trim())
            .filter(|l| !l.is_empty() && !l.contains('='))
            .filter_map(|l| l.split_whitespace().nth(1))
            .collect();
        assert_eq!(serde_fields::<LaunchEvent>(), msg);
        // v2: the same without the exit offset and the in-bore values.
        let v2: Vec<&str> = msg
            .iter()
            .copied()
            .filter(|f| {
                ![
                    "offset_ns",
                    "muzzle_velocity_m_s",
                    "peak_pressure_pa",
                    "time_in_bore_s",
                ]
                .contains(f)
            })
            .collect();
        assert_eq!(serde_fields::<LaunchEventV2>(), v2);
    }

    #[test]
    fn stamps_split_into_seconds_and_nanoseconds() {
        assert_eq!(
            Time::from_ns(1_500_000_001),
            Time {
                sec: 1,
                nanosec: 500_000_001
            }
        );
        assert_eq!(
            Time::from_ns(-1),
            Time {
                sec: -1,
                nanosec: 999_999_999
            }
        );
    }
}
