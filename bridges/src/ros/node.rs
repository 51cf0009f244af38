//! The bridge's ROS 2 node: its DDS participant, the topics and Trigger
//! services it offers, and what it does with them (publishing frames,
//! events and diagnostics; passing commands and service calls on, and
//! answering the calls when the loop has acknowledged them).

use std::collections::HashMap;
use std::net::{IpAddr, Ipv4Addr};
use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Server,
    ServiceMapping, ServiceTypeName, Subscription,
};

use rt_core::command::Handoff;
use rt_core::frame::MotionFrame;
use rt_core::pacing::realtime_ns;

use super::config::{RosConfig, RosError, Services};
use super::convert::{
    accel_of, actuator_command_of, imu_of, launch_event_of, platform_accel_of, platform_pose_of,
    platform_twist_of, record_of, twist_of,
};
use super::msgs::*;
use super::names::NameWatch;
use super::ports::{ROS_SERVICE_SENDER, ROS_TOPIC_SENDER, SERVICE_TIMEOUT};
use super::schema::{DIAGNOSTICS_DEPTH, EVENTS_DEPTH, SENSOR_DEPTH};
use super::stats::RosStats;
use crate::diag::Diagnostics;
use crate::wire::{CommandRecord, EventRecord, command_kind, event_kind, timing};

struct BodyTopics {
    /// Publish imu, accel, twist.
    on: [bool; 3],
    imu: Publisher<Imu>,
    accel: Publisher<AccelStamped>,
    twist: Publisher<TwistStamped>,
    body_frame: String,
}

struct PlatformTopics {
    /// Publish pose, twist, accel, actuators.
    on: [bool; 4],
    pose: Publisher<PoseStamped>,
    twist: Publisher<TwistStamped>,
    accel: Publisher<AccelStamped>,
    actuators: Publisher<Float64MultiArray>,
    frame: String,
}

/// Which service a call came in on: a Trigger service (its index) or
/// `~/set_isolation`.
#[derive(Clone, Copy)]
enum Via {
    Trigger(usize),
    Isolation,
}

struct Pending {
    server: Via,
    id: ros2_client::RmwRequestId,
    deadline: Instant,
}

pub(super) struct Bridge {
    cfg: RosConfig,
    _node: Node,
    truck: BodyTopics,
    launcher: BodyTopics,
    platform: PlatformTopics,
    diagnostics: Publisher<DiagnosticArray>,
    events: Publisher<LaunchEvent>,
    /// `~/command` (none with [`Services::NoCommands`]).
    command_sub: Option<Subscription<LaunchCommand>>,
    servers: Vec<(u32, Server<TriggerRequest, TriggerResponse>)>,
    /// `~/set_isolation` (the driver's node only).
    isolation: Option<Server<SetIsolationRequest, SetIsolationResponse>>,
    /// Other nodes of this node's name ([`NameWatch`]).
    names: NameWatch,
    pending: HashMap<u64, Pending>,
    next_request: u64,
    vehicle_frame: String,
    pub(super) stats: RosStats,
}

pub(crate) fn dds<E: std::fmt::Debug>(what: &str) -> impl FnOnce(E) -> RosError + '_ {
    move |e| RosError::Dds(format!("{what}: {e:?}"))
}

impl Bridge {
    pub(super) fn new(cfg: RosConfig) -> Result<Self, RosError> {
        cfg.check()?;
        let (mut node, name_watch) = node_in(
            cfg.domain_id,
            cfg.localhost_only,
            &cfg.namespace,
            &cfg.node_name,
        )?;
        let sensor = sensor_qos();
        let reliable = |depth| {
            QosProfile::publisher_default()
                .reliability_reliable(WhenFull::Wait(Duration::from_millis(5)))
                .durability(Durability::Volatile)
                .history(History::KeepLast { depth })
        };
        let prefix = cfg.frame_prefix.clone();
        let mut body = |name: &str, frame: &str| -> Result<BodyTopics, RosError> {
            let imu_t = node
                .create_topic(
                    &cfg.private(name, "imu")?,
                    MessageTypeName::new("sensor_msgs", "Imu"),
                    &sensor,
                )
                .map_err(dds("topic imu"))?;
            let acc_t = node
                .create_topic(
                    &cfg.private(name, "accel")?,
                    MessageTypeName::new("geometry_msgs", "AccelStamped"),
                    &sensor,
                )
                .map_err(dds("topic accel"))?;
            let tw_t = node
                .create_topic(
                    &cfg.private(name, "twist")?,
                    MessageTypeName::new("geometry_msgs", "TwistStamped"),
                    &sensor,
                )
                .map_err(dds("topic twist"))?;
            let wanted = |t: &str| {
                cfg.topics
                    .as_ref()
                    .is_none_or(|v| v.iter().any(|x| x == &format!("{name}/{t}")))
            };
            Ok(BodyTopics {
                on: [wanted("imu"), wanted("accel"), wanted("twist")],
                imu: node
                    .create_publisher(&imu_t, None)
                    .map_err(dds("imu publisher"))?,
                accel: node
                    .create_publisher(&acc_t, None)
                    .map_err(dds("accel publisher"))?,
                twist: node
                    .create_publisher(&tw_t, None)
                    .map_err(dds("twist publisher"))?,
                body_frame: format!("{prefix}{frame}"),
            })
        };
        let truck = body("truck", "truck_body")?;
        let launcher = body("launcher", "launcher")?;
        let platform = {
            let wanted = |t: &str| {
                cfg.topics
                    .as_ref()
                    .is_none_or(|v| v.iter().any(|x| x == &format!("platform/{t}")))
            };
            let topic = |node: &mut Node, t: &str, pkg: &str, ty: &str| {
                node.create_topic(
                    &cfg.private("platform", t)?,
                    MessageTypeName::new(pkg, ty),
                    &sensor,
                )
                .map_err(dds("platform topic"))
            };
            let pose_t = topic(&mut node, "pose_setpoint", "geometry_msgs", "PoseStamped")?;
            let twist_t = topic(&mut node, "twist_setpoint", "geometry_msgs", "TwistStamped")?;
            let accel_t = topic(&mut node, "accel_setpoint", "geometry_msgs", "AccelStamped")?;
            let act_t = topic(
                &mut node,
                "actuator_commands",
                "std_msgs",
                "Float64MultiArray",
            )?;
            PlatformTopics {
                on: [
                    wanted("pose_setpoint"),
                    wanted("twist_setpoint"),
                    wanted("accel_setpoint"),
                    wanted("actuator_commands"),
                ],
                pose: node
                    .create_publisher(&pose_t, None)
                    .map_err(dds("platform publisher"))?,
                twist: node
                    .create_publisher(&twist_t, None)
                    .map_err(dds("platform publisher"))?,
                accel: node
                    .create_publisher(&accel_t, None)
                    .map_err(dds("platform publisher"))?,
                actuators: node
                    .create_publisher(&act_t, None)
                    .map_err(dds("platform publisher"))?,
                frame: format!("{prefix}platform_base"),
            }
        };
        let diag_t = node
            .create_topic(
                &Name::new("/", "diagnostics").map_err(dds("name"))?,
                MessageTypeName::new("diagnostic_msgs", "DiagnosticArray"),
                &reliable(DIAGNOSTICS_DEPTH),
            )
            .map_err(dds("topic /diagnostics"))?;
        let diagnostics = node
            .create_publisher(&diag_t, None)
            .map_err(dds("diagnostics publisher"))?;
        let ev_t = node
            .create_topic(
                &cfg.private("", "events")?,
                MessageTypeName::new("launchsim_msgs", "LaunchEvent"),
                &reliable(EVENTS_DEPTH),
            )
            .map_err(dds("topic events"))?;
        let events = node
            .create_publisher(&ev_t, None)
            .map_err(dds("events publisher"))?;
        let cmd_t = node
            .create_topic(
                &cfg.private("", "command")?,
                MessageTypeName::new("launchsim_msgs", "LaunchCommand"),
                &reliable(100),
            )
            .map_err(dds("topic command"))?;
        let command_sub = match cfg.services {
            Services::NoCommands => None,
            _ => Some(
                node.create_subscription(&cmd_t, None)
                    .map_err(dds("command subscription"))?,
            ),
        };
        let service_qos = reliable(10);
        let mut server = |base: &str| {
            node.create_server::<TriggerRequest, TriggerResponse>(
                ServiceMapping::Cyclone,
                &cfg.private("", base)?,
                &ServiceTypeName::new("std_srvs", "Trigger"),
                service_qos.clone(),
                service_qos.clone(),
            )
            .map_err(dds("Trigger service"))
        };
        let names: &[(u32, &str)] = match cfg.services {
            Services::Driver => &[
                (command_kind::FIRE, "fire"),
                (command_kind::ABORT, "abort"),
                (command_kind::RESET, "reset"),
                (command_kind::ENGAGE, "engage"),
                (command_kind::PARK, "park"),
                (command_kind::ESTOP, "estop"),
            ],
            Services::Replay => &[
                (command_kind::PAUSE, "pause"),
                (command_kind::RESUME, "resume"),
                (command_kind::STEP, "step"),
            ],
            Services::NoCommands => &[],
        };
        let mut servers = Vec::with_capacity(names.len());
        for &(kind, base) in names {
            servers.push((kind, server(base)?));
        }
        let isolation = match cfg.services {
            Services::Driver => Some(
                node.create_server::<SetIsolationRequest, SetIsolationResponse>(
                    ServiceMapping::Cyclone,
                    &cfg.private("", "set_isolation")?,
                    &ServiceTypeName::new("launchsim_msgs", "SetIsolation"),
                    service_qos.clone(),
                    service_qos.clone(),
                )
                .map_err(dds("set_isolation service"))?,
            ),
            Services::Replay | Services::NoCommands => None,
        };
        Ok(Self {
            vehicle_frame: format!("{prefix}vehicle"),
            cfg,
            _node: node,
            truck,
            launcher,
            platform,
            diagnostics,
            events,
            command_sub,
            servers,
            isolation,
            names: name_watch,
            pending: HashMap::new(),
            next_request: 1,
            stats: RosStats::default(),
        })
    }

    pub(super) fn publish_frame(&mut self, f: &MotionFrame) {
        self.stats.frames += 1;
        if f.tick % self.cfg.decimation as u64 != 0 {
            return;
        }
        self.stats.published += 1;
        let stamp = Time::from_ns(f.wall_time_ns);
        let mut fails = 0;
        for (topics, b) in [(&self.truck, &f.truck), (&self.launcher, &f.launcher)] {
            if topics.on[0] {
                fails += topics
                    .imu
                    .publish(imu_of(b, stamp, &topics.body_frame))
                    .is_err() as u64;
            }
            if topics.on[1] {
                fails += topics
                    .accel
                    .publish(accel_of(b, stamp, &self.vehicle_frame))
                    .is_err() as u64;
            }
            if topics.on[2] {
                fails += topics
                    .twist
                    .publish(twist_of(b, stamp, &self.vehicle_frame))
                    .is_err() as u64;
            }
        }
        let (p, pt) = (&f.platform, &self.platform);
        if pt.on[0] {
            fails += pt
                .pose
                .publish(platform_pose_of(p, stamp, &pt.frame))
                .is_err() as u64;
        }
        if pt.on[1] {
            fails += pt
                .twist
                .publish(platform_twist_of(p, stamp, &pt.frame))
                .is_err() as u64;
        }
        if pt.on[2] {
            fails += pt
                .accel
                .publish(platform_accel_of(p, stamp, &pt.frame))
                .is_err() as u64;
        }
        if pt.on[3] {
            fails += pt.actuators.publish(actuator_command_of(p)).is_err() as u64;
        }
        self.stats.write_failures += fails;
    }

    fn respond(
        &mut self,
        server: Via,
        id: ros2_client::RmwRequestId,
        success: bool,
        message: String,
    ) {
        if success {
            self.stats.service_successes += 1;
        }
        let sent = match server {
            Via::Trigger(k) => self.servers[k]
                .1
                .send_response(id, TriggerResponse { success, message })
                .is_ok(),
            Via::Isolation => self.isolation.as_ref().is_some_and(|s| {
                s.send_response(id, SetIsolationResponse { success, message })
                    .is_ok()
            }),
        };
        if !sent {
            self.stats.write_failures += 1;
        }
    }

    /// A `~/set_isolation` call's command record, or why it is malformed.
    fn isolation_record(
        req: &SetIsolationRequest,
        request_id: u64,
    ) -> Result<CommandRecord, String> {
        let mode = match req.mode.as_str() {
            "passive" => 0,
            "active" => 1,
            "off-faulted" => 2,
            m => {
                return Err(format!(
                    "isolation mode '{m}': passive, active or off-faulted"
                ));
            }
        };
        let setting =
            rt_core::command::IsolationSetting::new(mode, req.set_gains.then_some(req.gains));
        Ok(CommandRecord::set_isolation(
            ROS_SERVICE_SENDER,
            request_id,
            timing::NOW,
            0,
            setting,
        ))
    }

    /// Hands a service call's record to the loop, remembering whom to answer.
    fn submit(
        &mut self,
        commands: &Handoff<CommandRecord>,
        rec: CommandRecord,
        via: Via,
        id: ros2_client::RmwRequestId,
    ) {
        if commands.push(rec) {
            self.pending.insert(
                rec.request_id,
                Pending {
                    server: via,
                    id,
                    deadline: Instant::now() + SERVICE_TIMEOUT,
                },
            );
        } else {
            self.stats.command_overflows += 1;
            self.respond(
                via,
                id,
                false,
                "the driver's command handoff is full".into(),
            );
        }
    }

    pub(super) fn on_event(&mut self, e: &EventRecord) {
        if self.events.publish(launch_event_of(e)).is_err() {
            self.stats.write_failures += 1;
        } else {
            self.stats.events += 1;
        }
        if e.sender != ROS_SERVICE_SENDER {
            return;
        }
        let done = match e.kind {
            // A fire is acknowledged when the launch happened; abort and reset when applied.
            event_kind::APPLIED => Some(true),
            event_kind::REJECTED | event_kind::CANCELLED => Some(false),
            _ => None,
        };
        if let Some(success) = done
            && let Some(p) = self.pending.remove(&e.request_id)
        {
            self.respond(p.server, p.id, success, e.text());
        }
    }

    pub(super) fn poll_inputs(&mut self, commands: &Handoff<CommandRecord>) {
        for w in self.names.poll() {
            // The ROS thread, off the loop: a warning on stderr, counted.
            eprintln!("launchsim: warning: {w}");
            self.stats.name_clashes += 1;
        }
        while let Some(Ok(Some((c, _)))) = self.command_sub.as_ref().map(|s| s.take()) {
            self.stats.topic_commands += 1;
            if !commands.push(record_of(&c, ROS_TOPIC_SENDER)) {
                self.stats.command_overflows += 1;
            }
        }
        for s in 0..self.servers.len() {
            while let Ok(Some((id, _req))) = self.servers[s].1.receive_request() {
                self.stats.service_calls += 1;
                let kind = self.servers[s].0;
                let request_id = self.next_request;
                self.next_request += 1;
                let rec = CommandRecord::new(kind, ROS_SERVICE_SENDER, request_id, timing::NOW, 0);
                self.submit(commands, rec, Via::Trigger(s), id);
            }
        }
        while let Some(Ok(Some((id, req)))) = self.isolation.as_ref().map(|s| s.receive_request()) {
            self.stats.service_calls += 1;
            let request_id = self.next_request;
            self.next_request += 1;
            match Self::isolation_record(&req, request_id) {
                Ok(rec) => self.submit(commands, rec, Via::Isolation, id),
                Err(why) => self.respond(Via::Isolation, id, false, why),
            }
        }
        let now = Instant::now();
        let expired: Vec<u64> = self
            .pending
            .iter()
            .filter(|(_, p)| p.deadline <= now)
            .map(|(&k, _)| k)
            .collect();
        for k in expired {
            if let Some(p) = self.pending.remove(&k) {
                self.respond(
                    p.server,
                    p.id,
                    false,
                    format!(
                        "no acknowledgement from the loop within {} s",
                        SERVICE_TIMEOUT.as_secs()
                    ),
                );
            }
        }
    }

    pub(super) fn fail_pending(&mut self, why: &str) {
        let all: Vec<Pending> = self.pending.drain().map(|(_, p)| p).collect();
        for p in all {
            self.respond(p.server, p.id, false, why.to_string());
        }
    }

    pub(super) fn publish_diagnostics(&mut self, d: &Diagnostics) {
        let msg = d.to_ros(Time::from_ns(realtime_ns()), &self.stats);
        if self.diagnostics.publish(msg).is_err() {
            self.stats.write_failures += 1;
        }
    }
}

/// A ROS 2 node in its own DDS participant, restricted to loopback if asked
/// (RustDDS `with_only_networks`); rosout and parameter services off (they
/// would need a spinner); secured as `ROS_SECURITY_*` ask (`security.rs`).
pub(crate) fn node_in(
    domain_id: u16,
    localhost_only: bool,
    namespace: &str,
    name: &str,
) -> Result<(Node, NameWatch), RosError> {
    let mut b = DomainParticipantBuilder::new(domain_id);
    if localhost_only {
        b = b.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    let participant = super::security::build(b, namespace, name)?;
    let ctx = Context::from_domain_participant(participant).map_err(dds("ROS 2 context"))?;
    let node_name = NodeName::new(namespace, name)
        .map_err(|e| RosError::Config(format!("node name {namespace}/{name}: {e:?}")))?;
    let watch = NameWatch::new(&ctx, node_name.fully_qualified_name())?;
    let node = ctx
        .new_node(
            node_name,
            NodeOptions::new()
                .enable_rosout(false)
                .start_parameter_services(false),
        )
        .map_err(dds("creating the node"))?;
    Ok((node, watch))
}

/// Sensor-data QoS of the per-tick topics: best effort, keep last
/// [`SENSOR_DEPTH`].
///
/// Why that deep, when ROS 2's sensor-data profile keeps 5. A DDS writer
/// applies KeepLast to samples it has not put on the wire yet: RustDDS's event
/// loop sends what the ROS thread wrote, and a newer sample replaces the oldest
/// once `depth` are waiting. The ROS thread writes every frame waiting in its
/// handoff back to back (several after any stall of this VM), and with depth 1
/// the soak's Cyclone DDS subscriber missed 0.3-1 % of the frames (single ones,
/// scattered; no kernel UDP drop, none reported lost by the reader); with 100
/// it missed none (NOTES.md, issue 16). 1000 is 1 s of frames at 1 kHz, the
/// longest stall of the event loop the writer absorbs; its memory is bounded
/// (6 topics × 1000 samples of ≤ 400 bytes).
pub(crate) fn sensor_qos() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .history(History::KeepLast {
            depth: SENSOR_DEPTH,
        })
}
