//! The instructor's live view: a Foxglove WebSocket server (the `foxglove`
//! crate's `WebSocketServer`, protocol `foxglove.sdk.v1`) in the driver,
//! bound to 127.0.0.1 unless told otherwise, fed by its own thread from
//! bounded handoffs of the loop's frames and the control thread's events.
//! Frames are decimated to [`ViewConfig::rate_hz`] (ticks whose index is a
//! multiple of the step); whatever the handoffs could not take is counted by
//! them (the run's summary and `/diagnostics`). The SDK queues each client's
//! messages with a bounded backlog and drops the oldest for a client that
//! does not read, so no client can hold this thread, and this thread cannot
//! hold the loop.
//!
//! Channels (log time: the frame's system-clock stamp, as in recordings):
//!
//! | topic | schema | what |
//! | --- | --- | --- |
//! | `/tf` | `foxglove.FrameTransforms` (protobuf) | vehicle → truck body, vehicle → launcher, platform base → platform |
//! | `<ns>/platform/scene` | `foxglove.SceneUpdate` | base and top joint rings, the six actuators coloured by stroke used |
//! | `<ns>/motion` | `launchsim.Motion` (JSON Schema) | every frame value, plus each actuator's share of its stroke |
//! | `<ns>/events` | `foxglove.Log` | every event the driver publishes, with its text |
//! | `<ns>/impacts` | `foxglove.SceneUpdate` | round impacts on the range/deviation plane (frame `range`: x along the aim, y left), the aim along x |

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use bridges::wire::{EventRecord, event_kind};
use foxglove::messages::{FrameTransforms, Log, SceneUpdate, log};
use foxglove::{ChannelBuilder, Context, PartialMetadata, Schema, WebSocketServer};
use rt_core::command::Handoff;
use rt_core::frame::MotionFrame;

use crate::scene;

/// The platform's joints and stroke, for the 3D scene.
#[derive(Clone, Debug)]
pub struct PlatformShape {
    /// Base joint centres, base frame, m.
    pub base_m: [[f64; 3]; 6],
    /// Top joint centres, platform frame, m.
    pub top_m: [[f64; 3]; 6],
    /// Shortest actuator, m.
    pub min_length_m: f64,
    /// Longest actuator, m.
    pub max_length_m: f64,
}

/// Settings of the view.
#[derive(Clone, Debug)]
pub struct ViewConfig {
    /// Address to bind (127.0.0.1 by default: the view is for this host).
    pub bind: String,
    /// Port (0: any free one; the driver prints the one it got).
    pub port: u16,
    /// Frames per second sent (at most the loop's rate).
    pub rate_hz: f64,
    /// The loop's tick, ns.
    pub dt_ns: u64,
    /// Topic namespace, e.g. `/launchsim`.
    pub namespace: String,
    /// Frame id prefix (as the ROS bridge's).
    pub frame_prefix: String,
    /// The platform, if the run has one.
    pub platform: Option<PlatformShape>,
}

/// The view's inputs.
pub struct ViewPorts {
    /// Every frame (its own handoff from the loop).
    pub frames: Arc<Handoff<MotionFrame>>,
    /// Every event (its own handoff from the control thread).
    pub events: Arc<Handoff<EventRecord>>,
}

/// What the view sent.
#[derive(Clone, Debug, Default)]
pub struct ViewReport {
    /// Frames taken from the handoff.
    pub frames_in: u64,
    /// Frames sent (after decimation) while someone watched the motion channel.
    pub frames_sent: u64,
    /// Events taken (sent to whoever watched the event log).
    pub events_sent: u64,
    /// Impacts shown.
    pub impacts: u64,
    /// Most clients connected at once.
    pub clients_max: usize,
}

/// The server could not start.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// Binding or starting the server.
    #[error(
        "the Foxglove WebSocket server on {addr}: {message} (--foxglove-port, --foxglove-bind, or --no-foxglove)"
    )]
    Start {
        /// `host:port`.
        addr: String,
        /// Why.
        message: String,
    },
    /// The view's thread.
    #[error("starting the Foxglove view thread: {0}")]
    Thread(std::io::Error),
}

/// A running view.
pub struct FoxgloveView {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<ViewReport>,
    addr: SocketAddr,
}

impl FoxgloveView {
    /// Where clients connect (`ws://` + this).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Sends what is left, stops the server, returns the report.
    pub fn finish(self) -> std::thread::Result<ViewReport> {
        self.stop.store(true, Ordering::Release);
        self.handle.join()
    }
}

/// Impacts kept for the scene (the oldest go first).
const MAX_IMPACTS: usize = 1000;

/// Starts the server and its thread.
pub fn spawn(cfg: ViewConfig, ports: ViewPorts) -> Result<FoxgloveView, ViewError> {
    let addr = format!("{}:{}", cfg.bind, cfg.port);
    let ctx = Context::new();
    let server = WebSocketServer::new()
        .name(format!("launchsim {}", env!("CARGO_PKG_VERSION")))
        .bind(cfg.bind.clone(), cfg.port)
        .context(&ctx)
        .start_blocking()
        .map_err(|e| ViewError::Start {
            addr: addr.clone(),
            message: e.to_string(),
        })?;
    let bound = SocketAddr::new(
        cfg.bind.parse().unwrap_or([127, 0, 0, 1].into()),
        server.port(),
    );
    let ns = cfg.namespace.trim_end_matches('/').to_string();
    let tf = ChannelBuilder::new("/tf")
        .context(&ctx)
        .build::<FrameTransforms>();
    let scene = ChannelBuilder::new(format!("{ns}/platform/scene"))
        .context(&ctx)
        .build::<SceneUpdate>();
    let impacts_ch = ChannelBuilder::new(format!("{ns}/impacts"))
        .context(&ctx)
        .build::<SceneUpdate>();
    let events_ch = ChannelBuilder::new(format!("{ns}/events"))
        .context(&ctx)
        .build::<Log>();
    let motion = ChannelBuilder::new(format!("{ns}/motion"))
        .message_encoding("json")
        .schema(Schema::new(
            "launchsim.Motion",
            "jsonschema",
            scene::motion_schema(),
        ))
        .context(&ctx)
        .build_raw()
        .map_err(|e| ViewError::Start {
            addr: addr.clone(),
            message: e.to_string(),
        })?;
    let every = ((1e9 / (cfg.dt_ns.max(1) as f64 * cfg.rate_hz.max(1e-3))).round() as u64).max(1);
    let stop = Arc::new(AtomicBool::new(false));
    let stop_in = stop.clone();
    let handle = std::thread::Builder::new()
        .name("launchsim-foxglove".into())
        .spawn(move || {
            // The context binds the channels to the server: it lives as long
            // as the thread (dropped, the channels stop reaching clients).
            let _ctx = ctx;
            let mut r = ViewReport::default();
            let mut impacts: Vec<(f64, f64)> = Vec::new();
            let prefix = cfg.frame_prefix.as_str();
            loop {
                let stopping = stop_in.load(Ordering::Acquire);
                let mut any = false;
                while let Some(f) = ports.frames.pop() {
                    any = true;
                    r.frames_in += 1;
                    if f.tick % every != 0 {
                        continue;
                    }
                    // Messages are built only for channels someone subscribed to.
                    let meta = PartialMetadata::with_log_time(f.wall_time_ns.max(0) as u64);
                    if tf.has_sinks() {
                        tf.log_with_meta(
                            &scene::transforms(&f, prefix, cfg.platform.is_some()),
                            meta,
                        );
                    }
                    if let Some(shape) = &cfg.platform
                        && scene.has_sinks()
                    {
                        scene.log_with_meta(&scene::platform_scene(shape, &f, prefix), meta);
                    }
                    if motion.has_sinks() {
                        motion.log_with_meta(&scene::motion_json(&f, cfg.platform.as_ref()), meta);
                        r.frames_sent += 1;
                    }
                }
                while let Some(e) = ports.events.pop() {
                    any = true;
                    let meta = PartialMetadata::with_log_time(e.wall_time_ns.max(0) as u64);
                    let level = match e.kind {
                        event_kind::REJECTED | event_kind::DROPPED | event_kind::OVERFLOW => {
                            log::Level::Warning
                        }
                        event_kind::FAULT | event_kind::STOPPAGE => log::Level::Error,
                        event_kind::STOP_STRUCK => log::Level::Warning,
                        _ => log::Level::Info,
                    };
                    if events_ch.has_sinks() {
                        events_ch.log_with_meta(
                            &Log {
                                timestamp: Some(scene::stamp(e.wall_time_ns)),
                                level: level as i32,
                                message: format!(
                                    "#{} {} at tick {}: {}",
                                    e.seq,
                                    e.kind_name(),
                                    e.tick,
                                    e.text()
                                ),
                                name: "launchsim".into(),
                                file: String::new(),
                                line: 0,
                            },
                            meta,
                        );
                    }
                    r.events_sent += 1;
                    if e.kind == event_kind::ROUND_IMPACT {
                        if impacts.len() == MAX_IMPACTS {
                            impacts.remove(0);
                        }
                        impacts.push((e.range_m, e.deviation_m));
                        r.impacts += 1;
                        impacts_ch.log_with_meta(
                            &scene::impact_scene(&impacts, e.wall_time_ns, prefix),
                            meta,
                        );
                    }
                }
                r.clients_max = r.clients_max.max(server.client_count());
                if stopping && !any {
                    break;
                }
                if !any {
                    std::thread::sleep(Duration::from_millis(5));
                }
            }
            server.stop().wait_blocking();
            r
        })
        .map_err(ViewError::Thread)?;
    Ok(FoxgloveView {
        stop,
        handle,
        addr: bound,
    })
}
