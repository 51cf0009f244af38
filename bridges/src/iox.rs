//! iceoryx2 services of the driver (zero-copy, same host).
//!
//! | service | pattern | payload | who writes | who reads |
//! | --- | --- | --- | --- | --- |
//! | `launchsim/motion` | publish-subscribe | [`MotionFrame`] | the motion thread, every tick's frame | platform controller, `launchsim echo`, Python |
//! | `launchsim/motion` | event | — | the motion thread, after each batch of frames | subscribers that sleep until a frame arrives |
//! | `launchsim/command` | publish-subscribe | [`CommandRecord`] | clients (`launchsim fire`, consoles) | the driver's control thread |
//! | `launchsim/command` | event | — | clients, after sending | the control thread (wakes it) |
//! | `launchsim/events` | publish-subscribe | [`EventRecord`] | the control thread | clients, consoles |
//! | `launchsim/events` | event | — | the control thread, after each batch | clients |
//!
//! Sizing. The motion service keeps, per subscriber, a buffer of
//! [`motion_buffer_len`] frames (200 ms at the run's rate, at least 256) and
//! the same history for late joiners, so a subscriber that lags by 100 ms
//! loses nothing; with safe overflow on, a subscriber that lags further loses
//! its oldest frames (visible as a gap in `tick`), and the publisher never
//! waits for anyone. The loop thread hands each frame to the motion thread
//! ([`crate::motion_thread`]), which loans, writes in place and sends, so that
//! iceoryx2's connection updates (heap and system calls when a client joins
//! or leaves) never run on the loop (tested in `tests/zero_alloc.rs`).
//!
//! Every node is created with signal handling disabled (the driver handles
//! SIGINT/SIGTERM itself) and with iceoryx2's default cleanup of dead nodes on
//! creation: after a `kill -9`, the next process to create a node removes what
//! the dead one left (`tests/iox_kill9.rs`).

use std::time::Duration;

use iceoryx2::config::Config;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use rt_core::executive::FrameSink;
use rt_core::frame::MotionFrame;

use crate::wire::{CommandRecord, EventRecord};

/// Service carrying the motion frames (and its event twin).
pub const MOTION_SERVICE: &str = "launchsim/motion";
/// Service carrying commands into the driver.
pub const COMMAND_SERVICE: &str = "launchsim/command";
/// Service carrying the driver's events.
pub const EVENT_SERVICE: &str = "launchsim/events";

/// Environment variable selecting an isolated iceoryx2 domain: the prefix of
/// every file iceoryx2 creates (its `global.prefix`, default `iox2_`). A
/// driver and its clients must agree on it; tests give each driver its own.
pub const PREFIX_ENV: &str = "LAUNCHSIM_IOX_PREFIX";

/// Clients that may send commands at once.
pub const MAX_COMMAND_PUBLISHERS: usize = 16;
/// Commands buffered for the control thread (woken by each client notification, at least every 10 ms).
pub const COMMAND_BUFFER: usize = 4096;
/// Events buffered per event subscriber.
pub const EVENT_BUFFER: usize = 4096;
/// Subscribers of the motion and event services.
pub const MAX_SUBSCRIBERS: usize = 16;

/// An iceoryx2 call failed; the message names the service and the step.
#[derive(Debug, thiserror::Error)]
#[error("iceoryx2: {0}")]
pub struct IoxError(pub String);

pub(crate) fn err<E: std::fmt::Debug>(what: impl std::fmt::Display) -> impl FnOnce(E) -> IoxError {
    move |e| IoxError(format!("{what}: {e:?}"))
}

/// Frames per subscriber buffer for ticks of `dt_ns`: 200 ms of frames, at
/// least 256 (twice the 100 ms a consumer may lag without loss).
pub fn motion_buffer_len(dt_ns: u64) -> usize {
    ((200_000_000 / dt_ns.max(1)) as usize).max(256)
}

/// A node for this process; `name` shows in iceoryx2's node list.
pub fn node(name: &str) -> Result<Node<ipc::Service>, IoxError> {
    // iceoryx2 warns on every start that no config file was found; keep its
    // errors, drop that noise (IOX2_LOG_LEVEL overrides).
    set_log_level_from_env_or(LogLevel::Error);
    let name = NodeName::new(name).map_err(err(format!("node name {name}")))?;
    let mut config = Config::global_config().clone();
    if let Ok(prefix) = std::env::var(PREFIX_ENV)
        && !prefix.is_empty()
    {
        config.global.prefix = FileName::new(prefix.as_bytes()).map_err(err(format!(
            "{PREFIX_ENV}={prefix} is not a valid file name prefix"
        )))?;
    }
    NodeBuilder::new()
        .name(&name)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(&config)
        .create::<ipc::Service>()
        .map_err(|e| IoxError(format!("creating node: {e:?}{}", not_ours(&config))))
}

/// Why a node could not be made, when it is the usual reason: iceoryx2 0.10
/// makes its directory, shared memory and sockets for its own user alone
/// (owner-only modes), so another user's process cannot reach a driver.
fn not_ours(config: &Config) -> String {
    use std::os::unix::fs::MetadataExt;
    let root = config.global.root_path().to_string();
    let Ok(meta) = std::fs::metadata(&root) else {
        return String::new();
    };
    // The effective uid (the second of /proc/self/status's `Uid:` line).
    let euid = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|t| {
            t.lines()
                .find_map(|l| l.strip_prefix("Uid:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u32>().ok())
        });
    if euid.is_none_or(|u| u == 0 || u == meta.uid()) || meta.mode() & 0o002 != 0 {
        return String::new();
    }
    format!(
        " ({root} belongs to uid {} with mode {:o}: iceoryx2 gives a driver's services to its own user \
         alone; run this as that user, e.g. through sudo -u; README: who may command)",
        meta.uid(),
        meta.mode() & 0o7777
    )
}

/// The node's iceoryx2 domain as the user sets it: `LAUNCHSIM_IOX_PREFIX=…`.
pub fn domain(node: &Node<ipc::Service>) -> String {
    format!("{PREFIX_ENV}={}", node.config().global.prefix)
}

pub(crate) fn service_name(s: &str) -> Result<ServiceName, IoxError> {
    ServiceName::new(s).map_err(err(format!("service name {s}")))
}

/// The loop thread's publisher of frames: a [`FrameSink`] that loans a
/// sample, writes the frame in place, sends it and notifies listeners.
pub struct MotionPublisher {
    publisher: Publisher<ipc::Service, MotionFrame, ()>,
    notifier: Notifier<ipc::Service>,
    /// Frames that could not be loaned or sent.
    pub send_failures: u64,
    /// Notifications that failed.
    pub notify_failures: u64,
}

impl MotionPublisher {
    /// Creates (or opens, if subscribers keep it alive) the motion services.
    /// Fails if another driver already publishes motion.
    pub fn create(node: &Node<ipc::Service>, dt_ns: u64) -> Result<Self, IoxError> {
        let name = service_name(MOTION_SERVICE)?;
        let buffer = motion_buffer_len(dt_ns);
        let service = node
            .service_builder(&name)
            .publish_subscribe::<MotionFrame>()
            .max_publishers(1)
            .max_subscribers(MAX_SUBSCRIBERS)
            .subscriber_max_buffer_size(buffer)
            .history_size(buffer)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(err(format!("service {MOTION_SERVICE}")))?;
        let publisher = service
            .publisher_builder()
            .max_loaned_samples(2)
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(err(format!(
                "publisher on {MOTION_SERVICE}: another launchsim driver runs on this iceoryx2 domain ({}); stop it, or give this one its own with {PREFIX_ENV}",
                domain(node)
            )))?;
        let event = node
            .service_builder(&name)
            .event()
            .max_notifiers(4)
            .max_listeners(MAX_SUBSCRIBERS)
            .open_or_create()
            .map_err(err(format!("event service {MOTION_SERVICE}")))?;
        let notifier = event
            .notifier_builder()
            .create()
            .map_err(err(format!("notifier on {MOTION_SERVICE}")))?;
        Ok(Self {
            publisher,
            notifier,
            send_failures: 0,
            notify_failures: 0,
        })
    }
}

impl MotionPublisher {
    /// Loans a sample, writes `frame` in place and sends it (no
    /// notification); counts and returns `false` if that failed.
    #[inline]
    pub fn send(&mut self, frame: &MotionFrame) -> bool {
        let sent = match self.publisher.loan_uninit() {
            Ok(sample) => sample.write_payload(*frame).send().is_ok(),
            Err(_) => false,
        };
        if !sent {
            self.send_failures += 1;
        }
        sent
    }

    /// Wakes the listeners; counts and returns `false` if that failed.
    #[inline]
    pub fn notify(&mut self) -> bool {
        let ok = self.notifier.notify().is_ok();
        if !ok {
            self.notify_failures += 1;
        }
        ok
    }
}

/// Sends and notifies per frame (replay). The driver's loop does not use
/// this: it publishes through [`crate::motion_thread`], because iceoryx2
/// connects new subscribers inside `send`.
impl FrameSink for MotionPublisher {
    #[inline]
    fn publish(&mut self, frame: &MotionFrame) -> bool {
        if !self.send(frame) {
            return false;
        }
        self.notify();
        true
    }
}

/// Waits until at least `n` subscribers are connected to the motion service
/// (a driver created it), polling every 10 ms, at most `timeout`; gives how
/// many there are; gives up when `stopped()` (a signal). For clients that
/// must see the first frame (a platform controller, a recorder of its own):
/// the history keeps only the last [`motion_buffer_len`] frames for late
/// joiners.
pub fn wait_for_motion_subscribers(
    n: usize,
    timeout: Duration,
    stopped: &dyn Fn() -> bool,
) -> Result<usize, IoxError> {
    let node = node("launchsim-wait")?;
    let service = node
        .service_builder(&service_name(MOTION_SERVICE)?)
        .publish_subscribe::<MotionFrame>()
        .open()
        .map_err(err(format!("service {MOTION_SERVICE}")))?;
    let start = std::time::Instant::now();
    loop {
        let have = service.dynamic_config().number_of_subscribers();
        if have >= n {
            return Ok(have);
        }
        if stopped() {
            return Err(IoxError(format!(
                "stopped by a signal while waiting for {n} subscriber(s) on {MOTION_SERVICE} ({have} there)"
            )));
        }
        if start.elapsed() >= timeout {
            return Err(IoxError(format!(
                "--wait-subscribers {n}: {have} subscriber(s) on {MOTION_SERVICE} after {:.1} s (--wait-timeout)",
                timeout.as_secs_f64()
            )));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// A subscriber of motion frames that can sleep until one arrives.
pub struct MotionSubscriber {
    subscriber: Subscriber<ipc::Service, MotionFrame, ()>,
    listener: Listener<ipc::Service>,
}

impl MotionSubscriber {
    /// Opens the motion services (fails if no driver has created them).
    pub fn open(node: &Node<ipc::Service>) -> Result<Self, IoxError> {
        let name = service_name(MOTION_SERVICE)?;
        let service = node
            .service_builder(&name)
            .publish_subscribe::<MotionFrame>()
            .open()
            .map_err(err(format!(
                "no launchsim driver is running (cannot open {MOTION_SERVICE})"
            )))?;
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(err(format!("subscriber on {MOTION_SERVICE}")))?;
        let event = node
            .service_builder(&name)
            .event()
            .open()
            .map_err(err(format!("opening event service {MOTION_SERVICE}")))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(err(format!("listener on {MOTION_SERVICE}")))?;
        Ok(Self {
            subscriber,
            listener,
        })
    }

    /// Waits up to `timeout` for a notification, then calls `f` with every
    /// frame received. Returns how many frames were delivered.
    pub fn wait_and_drain(
        &self,
        timeout: Duration,
        mut f: impl FnMut(&MotionFrame),
    ) -> Result<usize, IoxError> {
        let mut n = self.drain(&mut f)?;
        if n == 0 {
            self.listener
                .timed_wait(|_| {}, timeout)
                .map_err(err("waiting for a frame"))?;
            n = self.drain(&mut f)?;
        }
        Ok(n)
    }

    /// Calls `f` with every frame waiting.
    pub fn drain(&self, f: &mut impl FnMut(&MotionFrame)) -> Result<usize, IoxError> {
        let mut n = 0;
        while let Some(s) = self
            .subscriber
            .receive()
            .map_err(err(format!("receiving from {MOTION_SERVICE}")))?
        {
            f(s.payload());
            n += 1;
        }
        Ok(n)
    }
}

/// The driver's side of commands and events (owned by the control thread).
pub struct ControlPorts {
    commands: Subscriber<ipc::Service, CommandRecord, ()>,
    command_listener: Listener<ipc::Service>,
    events: Publisher<ipc::Service, EventRecord, ()>,
    event_notifier: Notifier<ipc::Service>,
}

impl ControlPorts {
    /// Creates the command and event services.
    pub fn create(node: &Node<ipc::Service>) -> Result<Self, IoxError> {
        // The events first: its single publisher is what names a second
        // driver on the same domain.
        let ename = service_name(EVENT_SERVICE)?;
        let events = node
            .service_builder(&ename)
            .publish_subscribe::<EventRecord>()
            .max_publishers(1)
            .max_subscribers(MAX_SUBSCRIBERS)
            .subscriber_max_buffer_size(EVENT_BUFFER)
            .history_size(16)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(err(format!("service {EVENT_SERVICE}")))?
            .publisher_builder()
            .max_loaned_samples(4)
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(err(format!(
                "publisher on {EVENT_SERVICE}: another launchsim driver runs on this iceoryx2 domain ({}); stop it, or give this one its own with {PREFIX_ENV}",
                domain(node)
            )))?;
        let event_notifier = node
            .service_builder(&ename)
            .event()
            .max_notifiers(4)
            .max_listeners(MAX_SUBSCRIBERS)
            .open_or_create()
            .map_err(err(format!("event service {EVENT_SERVICE}")))?
            .notifier_builder()
            .create()
            .map_err(err(format!("notifier on {EVENT_SERVICE}")))?;
        let cname = service_name(COMMAND_SERVICE)?;
        let commands = node
            .service_builder(&cname)
            .publish_subscribe::<CommandRecord>()
            .max_publishers(MAX_COMMAND_PUBLISHERS)
            // Only the control thread subscribes. Every client's publisher
            // data segment holds max_subscribers × COMMAND_BUFFER records, and
            // the driver maps it (under mlockall: resident) while the client
            // is connected: 1.9 MiB a client with one subscriber, 7.2 with
            // four (`scripts/soak`, NOTES issue 16).
            .max_subscribers(1)
            .subscriber_max_buffer_size(COMMAND_BUFFER)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(err(format!("service {COMMAND_SERVICE}")))?
            .subscriber_builder()
            .buffer_size(COMMAND_BUFFER)
            .create()
            .map_err(err(format!("subscriber on {COMMAND_SERVICE}")))?;
        let command_listener = node
            .service_builder(&cname)
            .event()
            .max_notifiers(MAX_COMMAND_PUBLISHERS)
            .max_listeners(4)
            .open_or_create()
            .map_err(err(format!("event service {COMMAND_SERVICE}")))?
            .listener_builder()
            .create()
            .map_err(err(format!("listener on {COMMAND_SERVICE}")))?;
        Ok(Self {
            commands,
            command_listener,
            events,
            event_notifier,
        })
    }

    /// Sleeps until a client notifies or `timeout` passes.
    pub fn wait_for_commands(&self, timeout: Duration) {
        let _ = self.command_listener.timed_wait(|_| {}, timeout);
    }

    /// Takes the next command, if any.
    pub fn next_command(&self) -> Result<Option<CommandRecord>, IoxError> {
        Ok(self
            .commands
            .receive()
            .map_err(err(format!("receiving from {COMMAND_SERVICE}")))?
            .map(|s| *s.payload()))
    }

    /// Publishes one event (no notification; see [`Self::notify_events`]).
    pub fn publish_event(&self, e: &EventRecord) -> Result<(), IoxError> {
        self.events
            .send_copy(*e)
            .map(|_| ())
            .map_err(err(format!("sending on {EVENT_SERVICE}")))
    }

    /// Wakes event listeners.
    pub fn notify_events(&self) {
        let _ = self.event_notifier.notify();
    }
}

/// A client of the driver: sends commands and reads events.
pub struct Client {
    commands: Publisher<ipc::Service, CommandRecord, ()>,
    command_notifier: Notifier<ipc::Service>,
    events: Subscriber<ipc::Service, EventRecord, ()>,
    event_listener: Listener<ipc::Service>,
}

impl Client {
    /// Opens the driver's services; fails with a clear message when no driver runs.
    pub fn open(node: &Node<ipc::Service>) -> Result<Self, IoxError> {
        let no_driver = |what: &str| format!("no launchsim driver is running ({what})");
        let ename = service_name(EVENT_SERVICE)?;
        let events = node
            .service_builder(&ename)
            .publish_subscribe::<EventRecord>()
            .open()
            .map_err(err(no_driver(&format!("cannot open {EVENT_SERVICE}"))))?
            .subscriber_builder()
            .create()
            .map_err(err(format!("subscriber on {EVENT_SERVICE}")))?;
        let event_listener = node
            .service_builder(&ename)
            .event()
            .open()
            .map_err(err(no_driver(&format!(
                "cannot open event service {EVENT_SERVICE}"
            ))))?
            .listener_builder()
            .create()
            .map_err(err(format!("listener on {EVENT_SERVICE}")))?;
        let cname = service_name(COMMAND_SERVICE)?;
        let commands = node
            .service_builder(&cname)
            .publish_subscribe::<CommandRecord>()
            .open()
            .map_err(err(no_driver(&format!("cannot open {COMMAND_SERVICE}"))))?
            .publisher_builder()
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(err(format!("publisher on {COMMAND_SERVICE}")))?;
        let command_notifier = node
            .service_builder(&cname)
            .event()
            .open()
            .map_err(err(no_driver(&format!(
                "cannot open event service {COMMAND_SERVICE}"
            ))))?
            .notifier_builder()
            .create()
            .map_err(err(format!("notifier on {COMMAND_SERVICE}")))?;
        Ok(Self {
            commands,
            command_notifier,
            events,
            event_listener,
        })
    }

    /// Sends a command without waking the driver (for bulk sends).
    pub fn send_quiet(&self, c: &CommandRecord) -> Result<usize, IoxError> {
        self.commands
            .send_copy(*c)
            .map_err(err(format!("sending on {COMMAND_SERVICE}")))
    }

    /// Sends a command and wakes the driver. Returns how many subscribers
    /// (drivers) received it.
    pub fn send(&self, c: &CommandRecord) -> Result<usize, IoxError> {
        let n = self.send_quiet(c)?;
        self.notify();
        Ok(n)
    }

    /// Wakes the driver's control thread.
    pub fn notify(&self) {
        let _ = self.command_notifier.notify();
    }

    /// Waits up to `timeout` for events and returns those waiting.
    pub fn wait_events(&self, timeout: Duration) -> Result<Vec<EventRecord>, IoxError> {
        let mut out = self.take_events()?;
        if out.is_empty() {
            self.event_listener
                .timed_wait(|_| {}, timeout)
                .map_err(err("waiting for events"))?;
            out = self.take_events()?;
        }
        Ok(out)
    }

    /// The events waiting, without waiting.
    pub fn take_events(&self) -> Result<Vec<EventRecord>, IoxError> {
        let mut out = Vec::new();
        while let Some(s) = self
            .events
            .receive()
            .map_err(err(format!("receiving from {EVENT_SERVICE}")))?
        {
            out.push(*s.payload());
        }
        Ok(out)
    }
}
