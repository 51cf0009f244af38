//! ROS 2 bridge through ros2-client (RustDDS), on its own thread.
//!
//! Topics and services of a node `N` in namespace `S` (`~` = `S/N`):
//!
//! | name | type | QoS | rate |
//! | --- | --- | --- | --- |
//! | `~/truck/imu`, `~/launcher/imu` | `sensor_msgs/Imu` | best effort, keep last 1000 (see `sensor_qos`) | loop rate / decimation |
//! | `~/truck/accel`, `~/launcher/accel` | `geometry_msgs/AccelStamped` | best effort, keep last 1000 (see `sensor_qos`) | loop rate / decimation |
//! | `~/truck/twist`, `~/launcher/twist` | `geometry_msgs/TwistStamped` | best effort, keep last 1000 (see `sensor_qos`) | loop rate / decimation |
//! | `/diagnostics` | `diagnostic_msgs/DiagnosticArray` | reliable, keep last 10 | 1 Hz |
//! | `~/events` | `launchsim_msgs/LaunchEvent` | reliable, keep last 256 | as they happen |
//! | `~/command` (subscribed) | `launchsim_msgs/LaunchCommand` | reliable, keep last 100 | — |
//! | `~/platform/pose_setpoint` | `geometry_msgs/PoseStamped` | best effort, keep last 1000 (see `sensor_qos`) | loop rate / decimation |
//! | `~/platform/twist_setpoint` | `geometry_msgs/TwistStamped` | best effort, keep last 1000 (see `sensor_qos`) | loop rate / decimation |
//! | `~/platform/accel_setpoint` | `geometry_msgs/AccelStamped` | best effort, keep last 1000 (see `sensor_qos`) | loop rate / decimation |
//! | `~/platform/actuator_commands` | `std_msgs/Float64MultiArray` (6 lengths, m: a `forward_command_controller`'s `~/commands`) | best effort, keep last 1000 (see `sensor_qos`) | loop rate / decimation |
//! | `~/fire`, `~/abort`, `~/reset`, `~/engage`, `~/park`, `~/estop` (services) | `std_srvs/Trigger` | reliable | — |
//! | `~/set_isolation` (service; models with vibro-isolation: `ww4`) | `launchsim_msgs/SetIsolation` (mode, optional gains; answered when applied, or with the reason) | reliable | — |
//!
//! The platform setpoints are in `<prefix>platform_base` (the motion base:
//! z up, origin at the centre of the base joints); the pose is that of the
//! platform top; twist and acceleration are the base-frame angular velocity
//! and acceleration of the limited Euler angles. Engage, park and e-stop
//! answer when the loop applied them (the platform then ramps; its state is
//! in the frame and on `/diagnostics`).
//!
//! Frames (REP-103, SI): `<prefix>vehicle` is fixed at the vehicle's static
//! equilibrium (x forward, y left, z up); `<prefix>truck_body` and
//! `<prefix>launcher` are the bodies' FLU frames. `Imu` is in the body frame
//! (orientation of the body in the vehicle frame, angular velocity and
//! specific force in the body frame); `AccelStamped` and `TwistStamped` are in
//! the vehicle frame. Header stamps are the system clock when the tick ran
//! (`MotionFrame::wall_time_ns`), so a message and the iceoryx2 frame of the
//! same tick carry the same stamp.
//!
//! The thread reads frames from its own bounded handoff; if DDS is slow,
//! absent or its readers crash, that handoff fills and overflows (counted,
//! on `/diagnostics`), and the loop never waits.

pub mod bare;
pub mod convert;
pub mod msgs;
pub mod schema;

pub use bare::BarePublisher;
pub use convert::{
    accel_of, actuator_command_of, imu_of, launch_event_of, platform_accel_of, platform_pose_of,
    platform_twist_of, record_of, record_of_event, rotate, twist_of,
};

mod config;
mod names;
mod node;
mod ports;
mod security;
pub(crate) mod stats;
mod thread;

pub use config::{
    RosConfig, RosError, Services, built_distro, check_distro, domain_id_from_env,
    localhost_only_from_env,
};
pub use ports::{ROS_SERVICE_SENDER, ROS_TOPIC_SENDER, RosPorts, SERVICE_TIMEOUT};
pub use stats::RosStats;
pub use thread::{RosBridge, spawn};
