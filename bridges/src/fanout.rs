//! The loop thread's frame sink: the iceoryx2 motion thread's outlet (optional) and any
//! number of bounded handoffs to slow consumers (ROS 2, the run's collector).
//! One tick's frame goes to each; none of them allocates or blocks.

use std::sync::Arc;

use rt_core::command::Handoff;
use rt_core::executive::FrameSink;
use rt_core::frame::MotionFrame;

use crate::motion_thread::MotionOutlet;

/// See the module documentation.
pub struct LoopSink {
    /// iceoryx2, if enabled.
    pub iox: Option<MotionOutlet>,
    /// Handoffs, each counting its own overflows.
    pub handoffs: Vec<Arc<Handoff<MotionFrame>>>,
}

impl FrameSink for LoopSink {
    #[inline]
    fn publish(&mut self, frame: &MotionFrame) -> bool {
        let mut ok = true;
        if let Some(p) = self.iox.as_mut() {
            ok &= p.publish(frame);
        }
        for h in &self.handoffs {
            ok &= h.push(*frame);
        }
        ok
    }
}
