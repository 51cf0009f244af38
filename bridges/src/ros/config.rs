//! Settings of the ROS 2 bridge and what it reads from the environment
//! (`ROS_DISTRO`, `ROS_DOMAIN_ID`, the discovery range), with their checks
//! and the node's private names.

use ros2_client::{Name, NodeName};

/// Settings of the ROS 2 bridge.
#[derive(Clone, Debug)]
pub struct RosConfig {
    /// Node name.
    pub node_name: String,
    /// Namespace, `/` or `/a/b`.
    pub namespace: String,
    /// DDS domain (ROS_DOMAIN_ID).
    pub domain_id: u16,
    /// Publish every n-th tick on the per-tick topics.
    pub decimation: u32,
    /// Restrict DDS to loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST or ROS_LOCALHOST_ONLY=1).
    pub localhost_only: bool,
    /// Prefix of frame ids.
    pub frame_prefix: String,
    /// Which Trigger services the node offers.
    pub services: Services,
    /// Per-tick topics to publish, as `truck/imu`, `launcher/accel`, …
    /// (`None`: all six).
    pub topics: Option<Vec<String>>,
}

/// The Trigger services of the node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Services {
    /// A live run: `~/fire`, `~/abort`, `~/reset`.
    #[default]
    Driver,
    /// A replay: `~/pause`, `~/resume`, `~/step`.
    Replay,
    /// A live run that takes no command over ROS 2 (`--no-ros-commands`):
    /// no service and no `~/command` subscription exist, so a peer finds
    /// nothing to call; commands come only over iceoryx2 (same host).
    NoCommands,
}

/// A ROS 2 setting or the environment is wrong.
#[derive(Debug, thiserror::Error)]
pub enum RosError {
    /// `ROS_DISTRO` names another distribution than the build's.
    #[error(
        "ROS_DISTRO={found} but this launchsim was built for ROS 2 {built}: the wire formats differ; \
         run it where ROS_DISTRO={built} (or unset), rebuild with `--no-default-features --features {found}` \
         (if supported: jazzy, humble), or pass --no-ros"
    )]
    Distro {
        /// The environment's.
        found: String,
        /// The build's.
        built: &'static str,
    },
    /// A setting is malformed.
    #[error("{0}")]
    Config(String),
    /// ros2-client failed.
    #[error("ROS 2: {0}")]
    Dds(String),
}

/// The distribution this build speaks on the wire.
pub fn built_distro() -> &'static str {
    ros2_client::COMPILED_ROS_DISTRO.as_str()
}

/// Checks `ROS_DISTRO` (if set) against the build.
pub fn check_distro(env: Option<&str>) -> Result<(), RosError> {
    match env {
        None | Some("") => Ok(()),
        Some(d) if d == built_distro() => Ok(()),
        Some(d) => Err(RosError::Distro {
            found: d.to_string(),
            built: built_distro(),
        }),
    }
}

/// Whether the ROS 2 environment asks for localhost-only discovery.
pub fn localhost_only_from_env() -> bool {
    let range = std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE").unwrap_or_default();
    let old = std::env::var("ROS_LOCALHOST_ONLY").unwrap_or_default();
    range.eq_ignore_ascii_case("LOCALHOST") || old == "1"
}

/// ROS_DOMAIN_ID from the environment (0 if unset); an error names the value.
pub fn domain_id_from_env() -> Result<u16, RosError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(s) if s.trim().is_empty() => Ok(0),
        Ok(s) => match s.trim().parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => Err(RosError::Config(format!(
                "ROS_DOMAIN_ID={s}: must be an integer in [0, 232]"
            ))),
        },
    }
}

impl RosConfig {
    pub(super) fn check(&self) -> Result<(), RosError> {
        NodeName::new(&self.namespace, &self.node_name).map_err(|e| {
            RosError::Config(format!(
                "node name {:?} in namespace {:?}: {e:?}",
                self.node_name, self.namespace
            ))
        })?;
        if self.decimation == 0 {
            return Err(RosError::Config(
                "--ros-decimation must be at least 1".into(),
            ));
        }
        if self.domain_id > 232 {
            return Err(RosError::Config(format!(
                "ROS domain {} outside [0, 232]",
                self.domain_id
            )));
        }
        Ok(())
    }

    /// `~/<sub>/<base>` as an absolute name.
    pub(super) fn private(&self, sub: &str, base: &str) -> Result<Name, RosError> {
        let mut ns = if self.namespace == "/" {
            String::new()
        } else {
            self.namespace.clone()
        };
        ns.push('/');
        ns.push_str(&self.node_name);
        if !sub.is_empty() {
            ns.push('/');
            ns.push_str(sub);
        }
        Name::new(&ns, base).map_err(|e| RosError::Config(format!("name {ns}/{base}: {e:?}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distro_mismatch_is_explained() {
        assert!(check_distro(None).is_ok());
        assert!(check_distro(Some(built_distro())).is_ok());
        let e = check_distro(Some("rolling")).expect_err("mismatch");
        let s = e.to_string();
        assert!(
            s.contains("ROS_DISTRO=rolling") && s.contains(built_distro()),
            "{s}"
        );
    }

    #[test]
    fn private_names_expand_under_the_node() {
        let cfg = RosConfig {
            node_name: "launchsim".into(),
            namespace: "/trainer".into(),
            domain_id: 0,
            decimation: 1,
            localhost_only: true,
            frame_prefix: String::new(),
            services: Services::Driver,
            topics: None,
        };
        let n = cfg.private("truck", "imu").expect("name");
        let node = NodeName::new("/trainer", "launchsim").expect("node");
        assert_eq!(
            n.to_dds_name("rt", &node, ""),
            "rt/trainer/launchsim/truck/imu"
        );
    }
}
