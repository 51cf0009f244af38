//! A second ROS 2 node with the driver's name: warned, not refused.
//!
//! Two nodes of one fully qualified name on one domain would share every
//! topic and service: a platform controller could take one driver's frames
//! for the other's, and a `~/fire` call would reach both. rcl only warns in
//! that case (names are not unique in ROS 2); so does launchsim. Every ROS 2
//! participant announces its nodes on `ros_discovery_info`
//! (rmw_dds_common's `ParticipantEntitiesInfo`, transient local); the watch
//! reads it and reports each other participant that declares a node of the
//! driver's name, once.

use std::collections::BTreeSet;

use ros2_client::Context;
use ros2_client::builtin_topics::ros_discovery;
use ros2_client::dds::rustdds::{TopicKind, no_key};
use ros2_client::entities_info::ParticipantEntitiesInfo;
use ros2_client::gid::Gid;

use super::config::RosError;

/// See the module documentation.
pub(crate) struct NameWatch {
    reader: no_key::DataReaderCdr<ParticipantEntitiesInfo>,
    name: String,
    own: Gid,
    seen: BTreeSet<Gid>,
}

impl NameWatch {
    /// Watches `ctx`'s domain for other nodes named `fq_name` (`/ns/node`).
    pub(crate) fn new(ctx: &Context, fq_name: String) -> Result<Self, RosError> {
        let dp = ctx.domain_participant();
        let dds = |what: &'static str| move |e| RosError::Dds(format!("{what}: {e:?}"));
        let topic = dp
            .create_topic(
                ros_discovery::TOPIC_NAME.to_string(),
                ros_discovery::TYPE_NAME.to_string(),
                &ros_discovery::QOS_PUB,
                TopicKind::NoKey,
            )
            .map_err(dds("ros_discovery_info topic"))?;
        let reader = dp
            .create_subscriber(&ros_discovery::QOS_PUB)
            .map_err(dds("ros_discovery_info subscriber"))?
            .create_datareader_no_key_cdr::<ParticipantEntitiesInfo>(
                &topic,
                Some(ros_discovery::QOS_PUB.clone()),
            )
            .map_err(dds("ros_discovery_info reader"))?;
        Ok(Self {
            reader,
            name: fq_name,
            own: ctx.participant_entities_info().gid(),
            seen: BTreeSet::new(),
        })
    }

    /// The warning for each participant newly seen declaring a node of this
    /// name (none most of the time; never blocks).
    pub(crate) fn poll(&mut self) -> Vec<String> {
        let mut out = Vec::new();
        while let Ok(Some(s)) = self.reader.take_next_sample() {
            let info = s.into_value();
            let gid = info.gid();
            if gid == self.own || self.seen.contains(&gid) {
                continue;
            }
            if info
                .nodes()
                .iter()
                .any(|n| n.fully_qualified_name() == self.name)
            {
                self.seen.insert(gid);
                out.push(format!(
                    "another ROS 2 node named {} is on this domain (participant {gid:?}): \
                     both answer the same services and publish on the same topics; \
                     give one --ros-node-name, --ros-namespace or --ros-domain-id of its own",
                    self.name
                ));
            }
        }
        out
    }
}
