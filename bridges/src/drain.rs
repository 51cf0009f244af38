//! The drain thread: pops frames and events from the loop's handoffs and
//! feeds them to consumers, sleeping briefly when both are empty. The loop
//! thread never waits for it; what the handoffs could not take is counted
//! there.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use rt_core::command::{Event, Handoff};
use rt_core::frame::MotionFrame;

/// Consumers fed by the drain thread.
pub trait Consumer: Send + 'static {
    /// A frame, in tick order.
    fn frame(&mut self, frame: &MotionFrame);
    /// An event, in emission order.
    fn event(&mut self, event: &Event);
}

/// A running drain thread.
pub struct Drain<C: Consumer> {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<C>,
}

/// Starts a drain thread over `frames` and `events`, polling every `poll`.
pub fn spawn<C: Consumer>(
    frames: Arc<Handoff<MotionFrame>>,
    events: Arc<Handoff<Event>>,
    mut consumer: C,
    poll: Duration,
) -> std::io::Result<Drain<C>> {
    let stop = Arc::new(AtomicBool::new(false));
    let stop_in = stop.clone();
    let handle = std::thread::Builder::new()
        .name("launchsim-drain".into())
        .spawn(move || {
            loop {
                // Read the flag before draining so that nothing pushed before stop is lost.
                let stopping = stop_in.load(Ordering::Acquire);
                let mut any = false;
                while let Some(e) = events.pop() {
                    consumer.event(&e);
                    any = true;
                }
                while let Some(f) = frames.pop() {
                    consumer.frame(&f);
                    any = true;
                }
                if stopping && !any {
                    return consumer;
                }
                if !any {
                    std::thread::sleep(poll);
                }
            }
        })?;
    Ok(Drain { stop, handle })
}

impl<C: Consumer> Drain<C> {
    /// Drains what is left, stops the thread and returns the consumer.
    pub fn finish(self) -> std::thread::Result<C> {
        self.stop.store(true, Ordering::Release);
        self.handle.join()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Count(u64, u64, u64);

    impl Consumer for Count {
        fn frame(&mut self, f: &MotionFrame) {
            assert_eq!(f.tick, self.0);
            self.0 += 1;
        }
        fn event(&mut self, _: &Event) {
            self.1 += 1;
        }
    }

    #[test]
    fn delivers_every_frame_in_order_before_finishing() {
        let frames = Handoff::new(64);
        let events = Handoff::new(8);
        let d = spawn(
            frames.clone(),
            events.clone(),
            Count::default(),
            Duration::from_micros(100),
        )
        .expect("spawn");
        let mut tick = 0;
        while tick < 10_000 {
            let f = MotionFrame {
                tick,
                ..MotionFrame::default()
            };
            if frames.push(f) {
                tick += 1;
            } else {
                std::thread::yield_now();
            }
        }
        events.push(Event::Dropped { first: 0, count: 1 });
        let c = d.finish().expect("join");
        assert_eq!(c.0, 10_000);
        assert_eq!(c.1, 1);
        let _ = c.2;
    }
}
