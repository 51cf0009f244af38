//! The iceoryx2 motion publisher on a thread of its own, fed by the loop.
//!
//! Why not publish from the loop thread. iceoryx2 0.10 connects a new
//! subscriber (or listener) inside the publisher's next `send` (`notify`):
//! `Publisher::send` → `update_connections` → `Sender::update_connection` →
//! `Connection::new`, which builds the shared memory's path in `String`s and
//! opens or creates it with system calls. A loop thread that sends would
//! allocate and do I/O on the tick whenever a client connects or leaves
//! (measured: 26 system allocations in 6 s with two `echo` clients coming and
//! going; NOTES.md, issue 16). The ports are single-threaded, so no other
//! thread can update the loop's ports for it.
//!
//! So the loop hands each frame to this thread through a bounded lock-free
//! [`Handoff`] and wakes it with [`Thread::unpark`] (an atomic swap, and a
//! futex wake only if the thread sleeps: no allocation, no lock). The thread
//! loans, writes and sends every waiting frame, then notifies listeners once.
//! Subscribers still read the frames zero-copy from shared memory; the hop
//! costs one copy of a frame and a thread wake-up. It runs at the loop's
//! SCHED_FIFO priority minus one when the loop has real-time priority, on the
//! loop's CPU when the loop is pinned: it runs the moment the loop sleeps,
//! on a core that is awake, and never preempts the loop (unpinned, the
//! wake-up of another core tripled the hop's median on this VM:
//! BENCHMARKS.md, issue 16). A frame that finds
//! the handoff full is dropped and counted; frames that waited for an
//! earlier tick's frame to be sent are counted as `delayed`.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::{JoinHandle, Thread};
use std::time::Duration;

use rt_core::command::Handoff;
use rt_core::executive::FrameSink;
use rt_core::frame::MotionFrame;
use rt_core::rt_setup::{self, RtConfig};

use crate::iox::{self, IoxError, MotionPublisher};

/// Frames the handoff holds: 256 ms at 1 kHz.
pub const MOTION_HANDOFF: usize = 256;

/// The loop's end: a [`FrameSink`] that pushes into the handoff and wakes the
/// publisher thread.
pub struct MotionOutlet {
    frames: Arc<Handoff<MotionFrame>>,
    waker: Thread,
}

impl MotionOutlet {
    /// The handoff, for its overflow counter.
    pub fn handoff(&self) -> &Arc<Handoff<MotionFrame>> {
        &self.frames
    }
}

impl FrameSink for MotionOutlet {
    #[inline]
    fn publish(&mut self, frame: &MotionFrame) -> bool {
        let ok = self.frames.push(*frame);
        self.waker.unpark();
        ok
    }
}

/// What the publisher thread did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MotionThreadReport {
    /// Frames sent to iceoryx2.
    pub sent: u64,
    /// Frames that could not be loaned or sent.
    pub send_failures: u64,
    /// Notifications that failed.
    pub notify_failures: u64,
    /// Frames that were not the only one waiting when the thread woke (they
    /// waited at least one tick longer than a wake-up).
    pub delayed: u64,
    /// Most frames waiting at one wake-up.
    pub max_batch: u64,
}

/// The running publisher thread.
///
/// Dropped without [`MotionThread::finish`] (an error while the driver
/// starts), it is told to stop and joined: the thread removes the motion
/// services as it ends, and a process that exited halfway through that left
/// files the next driver on the domain found half made
/// (`EventOpenError(HangsInCreation)`, seen in tests/iox_e2e.rs under load).
pub struct MotionThread {
    stop: Arc<AtomicBool>,
    thread: Thread,
    handle: Option<JoinHandle<MotionThreadReport>>,
}

/// Starts the publisher thread: creates its node and the motion services
/// (failing as [`MotionPublisher::create`] does) before returning. `rt` is the
/// loop's configuration; the thread takes its FIFO priority minus one.
pub fn spawn(dt_ns: u64, rt: &RtConfig) -> Result<(MotionThread, MotionOutlet), IoxError> {
    let frames = Handoff::<MotionFrame>::new(MOTION_HANDOFF);
    let stop = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), IoxError>>();
    let cfg = RtConfig {
        fifo_priority: rt.fifo_priority.map(|p| (p - 1).max(1)),
        lock_memory: false,
        // The loop's CPU: the thread runs there the moment the loop sleeps,
        // without waking another core (measured: BENCHMARKS.md, issue 16).
        cpu: rt.cpu,
        prefault_stack_bytes: 0,
        zero_wakeup_latency: false,
        spin_ns: 0,
    };
    let (frames_in, stop_in) = (frames.clone(), stop.clone());
    let handle = std::thread::Builder::new()
        .name("launchsim-motion".into())
        .spawn(move || {
            let created = iox::node("launchsim-motion")
                .and_then(|n| MotionPublisher::create(&n, dt_ns).map(|p| (n, p)));
            let (_node, mut publisher) = match created {
                Ok(x) => x,
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                    return MotionThreadReport::default();
                }
            };
            let _rt = rt_setup::apply(&cfg);
            let _ = ready_tx.send(Ok(()));
            serve(&frames_in, &stop_in, &mut publisher)
        })
        .map_err(|e| IoxError(format!("starting the motion publisher thread: {e}")))?;
    let thread = handle.thread().clone();
    match ready_rx.recv() {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            let _ = handle.join();
            return Err(e);
        }
        Err(_) => {
            let _ = handle.join();
            return Err(IoxError(
                "the motion publisher thread ended while starting".into(),
            ));
        }
    }
    let outlet = MotionOutlet {
        frames,
        waker: thread.clone(),
    };
    Ok((
        MotionThread {
            stop,
            thread,
            handle: Some(handle),
        },
        outlet,
    ))
}

fn serve(
    frames: &Handoff<MotionFrame>,
    stop: &AtomicBool,
    publisher: &mut MotionPublisher,
) -> MotionThreadReport {
    let mut r = MotionThreadReport::default();
    loop {
        // Read the flag before draining so that nothing pushed before stop is lost.
        let stopping = stop.load(Ordering::Acquire);
        let mut batch = 0u64;
        while let Some(f) = frames.pop() {
            if publisher.send(&f) {
                r.sent += 1;
            } else {
                r.send_failures += 1;
            }
            batch += 1;
        }
        if batch > 0 {
            if !publisher.notify() {
                r.notify_failures += 1;
            }
            r.delayed += batch - 1;
            r.max_batch = r.max_batch.max(batch);
        }
        if stopping {
            return r;
        }
        // The loop unparks after every frame; the timeout only bounds how
        // long a stop request waits.
        std::thread::park_timeout(Duration::from_millis(50));
    }
}

impl MotionThread {
    /// Sends what is left, stops the thread and returns its report.
    pub fn finish(mut self) -> std::thread::Result<MotionThreadReport> {
        self.stop.store(true, Ordering::Release);
        self.thread.unpark();
        match self.handle.take() {
            Some(h) => h.join(),
            None => Ok(MotionThreadReport::default()),
        }
    }
}

impl Drop for MotionThread {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        self.thread.unpark();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_frame_reaches_a_subscriber_in_order() {
        // SAFETY: this test binary's tests read no environment.
        unsafe {
            std::env::set_var(
                iox::PREFIX_ENV,
                format!("lstest_mthread_{}_", std::process::id()),
            )
        };
        let (thread, mut outlet) = spawn(1_000_000, &RtConfig::none()).expect("publisher thread");
        let node = iox::node("mthread-test").expect("node");
        let sub = iox::MotionSubscriber::open(&node).expect("subscriber");
        let mut got = Vec::new();
        for k in 0..200u64 {
            let f = MotionFrame {
                tick: k,
                ..MotionFrame::default()
            };
            assert!(outlet.publish(&f));
            if k % 50 == 49 {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        let report = thread.finish().expect("joined");
        sub.drain(&mut |f: &MotionFrame| got.push(f.tick))
            .expect("receive");
        assert_eq!(report.sent, 200);
        assert_eq!(report.send_failures, 0);
        // History and the buffer hold every frame (256 ≥ 200): all, in order.
        assert_eq!(got, (0..200).collect::<Vec<_>>());
    }
}
