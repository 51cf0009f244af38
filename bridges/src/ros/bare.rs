//! The bare ros2-client pair's publisher of the latency benchmark.

use std::net::{IpAddr, Ipv4Addr};

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::History;
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile,
};

use rt_core::frame::BodyKinematics;

use super::msgs::{Imu, Time};
use super::{RosError, check_distro, convert::imu_of, dds};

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
        let mut b = DomainParticipantBuilder::new(domain_id);
        if localhost_only {
            b = b.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
        }
        let participant = b.build().map_err(dds("creating the DDS participant"))?;
        let ctx = Context::from_domain_participant(participant).map_err(dds("ROS 2 context"))?;
        let mut node = ctx
            .new_node(
                NodeName::new("/", "launchsim").map_err(dds("node name"))?,
                NodeOptions::new()
                    .enable_rosout(false)
                    .start_parameter_services(false),
            )
            .map_err(dds("creating the node"))?;
        let sensor = QosProfile::subscription_default()
            .reliability_best_effort()
            .history(History::KeepLast { depth: 1 });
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
