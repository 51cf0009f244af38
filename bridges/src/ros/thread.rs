//! The ROS 2 bridge's thread: starting it (once its node and endpoints
//! exist), its loop, and stopping it.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use super::config::{RosConfig, RosError, check_distro};
use super::node::Bridge;
use super::ports::RosPorts;
use super::stats::RosStats;

/// A running ROS bridge.
pub struct RosBridge {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<RosStats>,
}

impl RosBridge {
    /// Drains what is left, stops and returns the counters.
    pub fn finish(self) -> std::thread::Result<RosStats> {
        self.stop.store(true, Ordering::Release);
        self.handle.join()
    }
}

/// Starts the ROS 2 bridge thread; returns once its node and endpoints exist
/// (or with the error that prevented them).
pub fn spawn(cfg: RosConfig, ports: RosPorts) -> Result<RosBridge, RosError> {
    check_distro(std::env::var("ROS_DISTRO").ok().as_deref())?;
    cfg.check()?;
    let stop = Arc::new(AtomicBool::new(false));
    let stop_in = stop.clone();
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), RosError>>();
    let handle = std::thread::Builder::new()
        .name("launchsim-ros".into())
        .spawn(move || {
            let mut bridge = match Bridge::new(cfg) {
                Ok(b) => {
                    let _ = ready_tx.send(Ok(()));
                    b
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                    return RosStats::default();
                }
            };
            loop {
                let stopping = stop_in.load(Ordering::Acquire);
                let mut any = false;
                while let Some(e) = ports.events.pop() {
                    bridge.on_event(&e);
                    any = true;
                }
                while let Some(f) = ports.frames.pop() {
                    bridge.publish_frame(&f);
                    any = true;
                }
                while let Some(d) = ports.diagnostics.pop() {
                    bridge.publish_diagnostics(&d);
                    any = true;
                }
                bridge.poll_inputs(&ports.commands);
                if stopping && !any {
                    // The control thread has stopped: nothing will answer
                    // these any more.
                    bridge.fail_pending("the driver is stopping");
                    return bridge.stats;
                }
                if !any {
                    // Short sleeps: this bounds the added latency of a frame
                    // (≤ 200 µs) at ~5000 wake-ups/s of a non-RT thread.
                    std::thread::sleep(Duration::from_micros(200));
                }
            }
        })
        .map_err(|e| RosError::Dds(format!("spawning the ROS thread: {e}")))?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok(RosBridge { stop, handle }),
        Ok(Err(e)) => {
            let _ = handle.join();
            Err(e)
        }
        Err(_) => Err(RosError::Dds("the ROS thread ended while starting".into())),
    }
}
