"""ROS 2 message types as Cyclone DDS IDL structs with the ROS 2 wire names
(`<pkg>::msg::dds_::<Type>_`), standing in for rclpy: what a ROS 2 node
on rmw_cyclonedds sends and receives."""
from dataclasses import dataclass

import cyclonedds.idl.annotations as annotate
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float64, int32, int64, sequence, uint8, uint32, uint64


@dataclass
@annotate.final
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
@annotate.final
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
@annotate.final
class Imu(IdlStruct, typename="sensor_msgs::msg::dds_::Imu_"):
    header: Header
    orientation: Quaternion
    orientation_covariance: array[float64, 9]
    angular_velocity: Vector3
    angular_velocity_covariance: array[float64, 9]
    linear_acceleration: Vector3
    linear_acceleration_covariance: array[float64, 9]


@dataclass
@annotate.final
class Accel(IdlStruct, typename="geometry_msgs::msg::dds_::Accel_"):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
class AccelStamped(IdlStruct, typename="geometry_msgs::msg::dds_::AccelStamped_"):
    header: Header
    accel: Accel


@dataclass
@annotate.final
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
class TwistStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TwistStamped_"):
    header: Header
    twist: Twist


@dataclass
@annotate.final
class KeyValue(IdlStruct, typename="diagnostic_msgs::msg::dds_::KeyValue_"):
    key: str
    value: str


@dataclass
@annotate.final
class DiagnosticStatus(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticStatus_"):
    level: uint8
    name: str
    message: str
    hardware_id: str
    values: sequence[KeyValue]


@dataclass
@annotate.final
class DiagnosticArray(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticArray_"):
    header: Header
    status: sequence[DiagnosticStatus]


# Services as rmw_cyclonedds carries them: a 16-byte request header (client
# guid, sequence number) in front of the request and reply.
@dataclass
@annotate.final
class TriggerRequest(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Request_"):
    client_guid: uint64
    sequence_number: int64
    structure_needs_at_least_one_member: uint8


@dataclass
@annotate.final
class TriggerResponse(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Response_"):
    client_guid: uint64
    sequence_number: int64
    success: bool
    message: str


@dataclass
@annotate.final
class SetIsolationRequest(IdlStruct, typename="launchsim_msgs::srv::dds_::SetIsolation_Request_"):
    client_guid: uint64
    sequence_number: int64
    mode: str
    set_gains: bool
    gains: array[float64, 4]


@dataclass
@annotate.final
class SetIsolationResponse(IdlStruct, typename="launchsim_msgs::srv::dds_::SetIsolation_Response_"):
    client_guid: uint64
    sequence_number: int64
    success: bool
    message: str


@dataclass
@annotate.final
class LaunchCommand(IdlStruct, typename="launchsim_msgs::msg::dds_::LaunchCommand_"):
    request_id: uint64
    kind: uint8
    timing: uint8
    time_ns: int64
    has_elevation: bool
    elevation_rad: float64
    program: str
    shot_offsets_ns: sequence[int64]


@dataclass
@annotate.final
class LaunchEvent(IdlStruct, typename="launchsim_msgs::msg::dds_::LaunchEvent_"):
    header: Header
    seq: uint64
    kind: uint8
    tick: uint64
    sim_time_ns: uint64
    sender: uint64
    request_id: uint64
    command_kind: uint8
    reason: uint32
    count: uint64
    shot: uint32
    shots: uint32
    tube: uint32
    offset_ns: uint32
    elevation_rad: float64
    traverse_rad: float64
    range_m: float64
    deviation_m: float64
    time_of_flight_s: float64
    muzzle_velocity_m_s: float64
    peak_pressure_pa: float64
    time_in_bore_s: float64
    text: str


@dataclass
@annotate.final
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
@annotate.final
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
@annotate.final
class MultiArrayDimension(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayDimension_"):
    label: str
    size: uint32
    stride: uint32


@dataclass
@annotate.final
class MultiArrayLayout(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayLayout_"):
    dim: sequence[MultiArrayDimension]
    data_offset: uint32


@dataclass
@annotate.final
class Float64MultiArray(IdlStruct, typename="std_msgs::msg::dds_::Float64MultiArray_"):
    layout: MultiArrayLayout
    data: sequence[float64]
