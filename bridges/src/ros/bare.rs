//! The bare ros2-client pair's publisher of the latency benchmark.

use ros2_client::{MessageTypeName, Name, Node, Publisher};

use rt_core::frame::BodyKinematics;

use super::config::{RosError, check_distro};
use super::convert::imu_of;
use super::msgs::{Imu, Time};
use super::node::{dds, node_in, sensor_qos};

/// The bare ros2-client pair's publisher for the latency benchmark: one
/// `sensor_msgs/Imu` topic, `/launchsim/truck/imu`, with the driver's QoS and
/// participant settings, and nothing else.
pub struct BarePublisher {
    _node: Node,
    imu: Publisher<Imu>,
}

impl BarePublisher {
    /// A node `/launchsim` in `domain_id`, loopback-only if asked.
    pub fn new(domain_id: u16, localhost_only: bool) -> Result<Self, RosError> {
        check_distro(std::env::var("ROS_DISTRO").ok().as_deref())?;
        let (mut node, _names) = node_in(domain_id, localhost_only, "/", "launchsim")?;
        let sensor = sensor_qos();
        let topic = node
            .create_topic(
                &Name::new("/launchsim/truck", "imu").map_err(dds("name"))?,
                MessageTypeName::new("sensor_msgs", "Imu"),
                &sensor,
            )
            .map_err(dds("topic imu"))?;
        let imu = node
            .create_publisher(&topic, None)
            .map_err(dds("imu publisher"))?;
        Ok(Self { _node: node, imu })
    }

    /// Publishes one Imu of `b` stamped `wall_ns`; false if the write failed.
    pub fn publish(&self, b: &BodyKinematics, wall_ns: i64) -> bool {
        self.imu
            .publish(imu_of(b, Time::from_ns(wall_ns), "launchsim_truck_body"))
            .is_ok()
    }
}
