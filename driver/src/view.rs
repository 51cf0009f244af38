//! The live Foxglove view of a paced run (`stations::foxglove_view`): its
//! options, its handoffs, and its line in the summary.

use std::sync::Arc;

use bridges::control::{ControlPortsSpec, OverflowCounter, overflow_counter};
use rt_core::command::Handoff;
use rt_core::frame::MotionFrame;
use stations::foxglove_view::{
    self, FoxgloveView, PlatformShape, ViewConfig, ViewPorts, ViewReport,
};

use crate::plan::Plan;

/// Where the view listens and how often it sends.
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// Address to bind.
    pub bind: String,
    /// Port (0: any free one).
    pub port: u16,
    /// Frames per second.
    pub rate_hz: f64,
}

/// The view's settings for a plan.
pub fn config(o: &ViewOptions, plan: &Plan, namespace: String, frame_prefix: String) -> ViewConfig {
    config_for(
        o,
        plan.dt_ns,
        Some(&plan.platform.config),
        namespace,
        frame_prefix,
    )
}

/// The view's settings for a tick and a platform (if any).
pub fn config_for(
    o: &ViewOptions,
    dt_ns: u64,
    platform: Option<&rt_core::cueing::PlatformConfig>,
    namespace: String,
    frame_prefix: String,
) -> ViewConfig {
    ViewConfig {
        bind: o.bind.clone(),
        port: o.port,
        rate_hz: o.rate_hz,
        dt_ns,
        namespace,
        frame_prefix,
        platform: platform.map(|p| PlatformShape {
            base_m: p.geometry.base_m,
            top_m: p.geometry.top_m,
            min_length_m: p.actuators.min_length_m,
            max_length_m: p.actuators.max_length_m,
        }),
    }
}

/// Starts the view with its own handoffs (2 s of frames at 1 kHz, 4096
/// events), counted in the summary. A view that cannot start (its port
/// taken) is a warning: the run goes on without it.
pub fn start(
    cfg: ViewConfig,
    handoffs: &mut Vec<Arc<Handoff<MotionFrame>>>,
    counters: &mut Vec<OverflowCounter>,
    spec: &mut ControlPortsSpec,
    say: &dyn Fn(&str),
    warn: &dyn Fn(&str),
) -> Option<FoxgloveView> {
    let ports = ViewPorts {
        frames: Handoff::new(2048),
        events: Handoff::new(4096),
    };
    let (frames, events) = (ports.frames.clone(), ports.events.clone());
    let rate = cfg.rate_hz;
    match foxglove_view::spawn(cfg, ports) {
        Ok(v) => {
            say(&format!(
                "Foxglove live view on ws://{} ({rate} Hz; open foxglove/launchsim-layout.json)",
                v.addr()
            ));
            counters.push(overflow_counter(
                "frames not taken by the Foxglove view",
                &frames,
            ));
            counters.push(overflow_counter(
                "events not taken by the Foxglove view",
                &events,
            ));
            handoffs.push(frames);
            spec.view_events = Some(events);
            Some(v)
        }
        Err(e) => {
            warn(&format!("no live view: {e}"));
            None
        }
    }
}

/// The summary's line.
pub fn line(r: &ViewReport) -> String {
    format!(
        "foxglove: {} of {} frames sent, {} events, {} impacts; at most {} client(s) at once",
        r.frames_sent, r.frames_in, r.events_sent, r.impacts, r.clients_max
    )
}
