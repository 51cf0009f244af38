//! The console's connection to a driver over iceoryx2: the status, the
//! motion frames (the newest one kept), the events and the command port. It
//! survives the driver stopping: with no status for [`STALE`] it lets go of
//! the services (so that they can go when the driver has gone) and tries to
//! open them again every [`RETRY`].

use std::time::{Duration, Instant};

use bridges::iox::{self, Client, IoxError, MotionSubscriber};
use bridges::status::{StatusRecord, StatusSubscriber};
use bridges::wire::{CommandRecord, EventRecord};
use iceoryx2::prelude::*;
use rt_core::MotionFrame;

/// No status for this long (it comes once a second): the driver is gone.
pub const STALE: Duration = Duration::from_millis(2500);
/// How often a console without a driver tries to open its services.
pub const RETRY: Duration = Duration::from_millis(500);

struct Ports {
    status: StatusSubscriber,
    motion: MotionSubscriber,
    client: Client,
}

/// What a poll brought.
#[derive(Default)]
pub struct Polled {
    /// The newest status, if one came.
    pub status: Option<StatusRecord>,
    /// The newest frame, if any came.
    pub frame: Option<MotionFrame>,
    /// Every event that came, in order.
    pub events: Vec<EventRecord>,
}

/// The connection.
pub struct Link {
    node: Option<Node<ipc::Service>>,
    ports: Option<Ports>,
    last_status: Instant,
    last_try: Option<Instant>,
    /// Why there is no driver (the last open's error), while there is none.
    pub why: String,
}

impl Link {
    /// A link that connects on the first [`Link::poll`].
    pub fn new() -> Self {
        Self {
            node: None,
            ports: None,
            last_status: Instant::now(),
            last_try: None,
            why: "not connected yet".into(),
        }
    }

    /// Whether a driver is connected.
    pub fn connected(&self) -> bool {
        self.ports.is_some()
    }

    fn open(&mut self) -> Result<(), IoxError> {
        if self.node.is_none() {
            self.node = Some(iox::node(&format!(
                "launchsim-console-{}",
                std::process::id()
            ))?);
        }
        let Some(node) = self.node.as_ref() else {
            return Err(IoxError("no iceoryx2 node".into()));
        };
        let status = StatusSubscriber::open(node).map_err(|e| {
            IoxError(format!(
                "no launchsim driver is running on this iceoryx2 domain ({}): {e}",
                iox::domain(node)
            ))
        })?;
        let motion = MotionSubscriber::open(node)?;
        let client = Client::open(node)?;
        self.ports = Some(Ports {
            status,
            motion,
            client,
        });
        self.last_status = Instant::now();
        Ok(())
    }

    fn drop_ports(&mut self, why: String) {
        self.ports = None;
        self.why = why;
    }

    /// Connects if need be, then takes what arrived.
    pub fn poll(&mut self) -> Polled {
        let mut out = Polled::default();
        if self.ports.is_none() {
            let due = self.last_try.is_none_or(|t| t.elapsed() >= RETRY);
            if !due {
                return out;
            }
            self.last_try = Some(Instant::now());
            if let Err(e) = self.open() {
                self.why = e.to_string();
                return out;
            }
        }
        let Some(p) = self.ports.as_ref() else {
            return out;
        };
        let status = p.status.latest();
        let mut frame = None;
        let frames = p.motion.drain(&mut |f: &MotionFrame| frame = Some(*f));
        let events = p.client.take_events();
        match (status, frames, events) {
            (Ok(s), Ok(_), Ok(e)) => {
                if s.is_some() {
                    self.last_status = Instant::now();
                }
                out = Polled {
                    status: s,
                    frame,
                    events: e,
                };
                if self.last_status.elapsed() >= STALE {
                    self.drop_ports(format!(
                        "the driver stopped answering (no status for {:.1} s)",
                        STALE.as_secs_f64()
                    ));
                }
            }
            (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
                self.drop_ports(format!("lost the driver: {e}"))
            }
        }
        out
    }

    /// Sends a command; the number of drivers that received it.
    pub fn send(&mut self, c: &CommandRecord) -> Result<usize, String> {
        let Some(p) = self.ports.as_ref() else {
            return Err(format!("no driver: {}", self.why));
        };
        p.client.send(c).map_err(|e| e.to_string())
    }
}

impl Default for Link {
    fn default() -> Self {
        Self::new()
    }
}
