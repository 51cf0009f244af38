//! The driver's status on iceoryx2 (`launchsim/status`), for consoles: what
//! runs (model, profile, its programs) and the loop's statistics, published
//! by the control thread once a second (when the loop's snapshot arrives)
//! and kept as history 1, so a console that joins sees the last one at once.
//!
//! `StatusRecord` (784 bytes, alignment 8; C and Python twins in
//! `bridges/include/launchsim.h` and `bridges/python/launchsim_types.py`):
//!
//! | offset | field | type | meaning |
//! | --- | --- | --- | --- |
//! | 0 | `version` | u32 | [`STATUS_RECORD_VERSION`] |
//! | 4 | `platform_state` | u32 | the platform's state (`PlatformSetpoint.state`), [`NO_PLATFORM`] without one |
//! | 8 | `wall_time_ns` | i64 | system clock when published |
//! | 16 | `dt_ns` | u64 | tick length |
//! | 24 | `next_tick` | u64 | the next tick to run when the loop took the snapshot |
//! | 32 | `ticks` … `faults` | u64\[8\] | ticks run, late, overruns, dropped, frames the sinks could not take, events the loop could not hand off, commands the executive rejected, model faults |
//! | 96 | `wake_ns` | u64\[4\] | wake-up latency p50, p99, p99.9, max over the run, ns |
//! | 128 | `compute_ns` | u64\[4\] | tick compute p50, p99, p99.9, max, ns |
//! | 160 | `limited_ticks` | u64 | ticks in which the platform's gate limited the motion |
//! | 168 | `park_bound_ns` | u64 | the profile's bound from park to parked |
//! | 176 | `estop_bound_ns` | u64 | … from e-stop to parked |
//! | 184 | `program_count` | u32 | names in `programs` |
//! | 188 | `reserved` | u32 | zero |
//! | 192 | `model` | u8\[16\] | the model (`mfu`, `bm21`, …), NUL-padded |
//! | 208 | `profile` | u8\[64\] | the profile's source, NUL-padded (truncated) |
//! | 272 | `programs` | u8\[16\]\[32\] | the profile's programs, NUL-padded names |

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use crate::iox::{IoxError, MAX_SUBSCRIBERS, err, service_name};
use crate::wire::{PROGRAM_NAME_LEN, copy_truncated, nul_padded_text};
use rt_core::stats::LiveStats;

/// The service.
pub const STATUS_SERVICE: &str = "launchsim/status";
/// Layout version of [`StatusRecord`].
pub const STATUS_RECORD_VERSION: u32 = 1;
/// iceoryx2 type name of [`StatusRecord`].
pub const STATUS_RECORD_TYPE_NAME: &str = "launchsim_StatusRecord_v1";
/// `platform_state` of a run without a platform.
pub const NO_PLATFORM: u32 = u32::MAX;
/// Program names a status carries (the first of the profile's).
pub const MAX_STATUS_PROGRAMS: usize = 16;

/// The driver's status. See the module documentation for the layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("launchsim_StatusRecord_v1")]
pub struct StatusRecord {
    /// [`STATUS_RECORD_VERSION`].
    pub version: u32,
    /// The platform's state, or [`NO_PLATFORM`].
    pub platform_state: u32,
    /// System clock at publication, ns since the Unix epoch.
    pub wall_time_ns: i64,
    /// Tick length, ns.
    pub dt_ns: u64,
    /// The next tick to run.
    pub next_tick: u64,
    /// Ticks run.
    pub ticks: u64,
    /// Late ticks.
    pub late: u64,
    /// Overruns.
    pub overruns: u64,
    /// Dropped ticks.
    pub dropped: u64,
    /// Frames the sinks could not take.
    pub sink_overflows: u64,
    /// Events the loop could not hand off.
    pub event_overflows: u64,
    /// Commands the executive rejected.
    pub rejected_commands: u64,
    /// Model faults caught.
    pub faults: u64,
    /// Wake-up latency p50, p99, p99.9, max, ns.
    pub wake_ns: [u64; 4],
    /// Tick compute p50, p99, p99.9, max, ns.
    pub compute_ns: [u64; 4],
    /// Ticks the gate limited.
    pub limited_ticks: u64,
    /// Park bound, ns.
    pub park_bound_ns: u64,
    /// E-stop bound, ns.
    pub estop_bound_ns: u64,
    /// Names in `programs`.
    pub program_count: u32,
    /// Zero.
    pub reserved: u32,
    /// The model, NUL-padded.
    pub model: [u8; 16],
    /// The profile's source, NUL-padded.
    pub profile: [u8; 64],
    /// The profile's programs, NUL-padded names.
    pub programs: [[u8; PROGRAM_NAME_LEN]; MAX_STATUS_PROGRAMS],
}

impl Default for StatusRecord {
    fn default() -> Self {
        Self {
            version: STATUS_RECORD_VERSION,
            platform_state: NO_PLATFORM,
            wall_time_ns: 0,
            dt_ns: 0,
            next_tick: 0,
            ticks: 0,
            late: 0,
            overruns: 0,
            dropped: 0,
            sink_overflows: 0,
            event_overflows: 0,
            rejected_commands: 0,
            faults: 0,
            wake_ns: [0; 4],
            compute_ns: [0; 4],
            limited_ticks: 0,
            park_bound_ns: 0,
            estop_bound_ns: 0,
            program_count: 0,
            reserved: 0,
            model: [0; 16],
            profile: [0; 64],
            programs: [[0; PROGRAM_NAME_LEN]; MAX_STATUS_PROGRAMS],
        }
    }
}

impl StatusRecord {
    /// What runs: the model, the profile's source and its programs (the
    /// first [`MAX_STATUS_PROGRAMS`]); the statistics empty.
    pub fn identity(model: &str, profile: &str, programs: &[String]) -> Self {
        let mut s = Self::default();
        copy_truncated(model, &mut s.model);
        copy_truncated(profile, &mut s.profile);
        for (slot, name) in s.programs.iter_mut().zip(programs) {
            copy_truncated(name, slot);
            s.program_count += 1;
        }
        s
    }

    /// This identity with the loop's snapshot `l`.
    pub fn with_live(&self, l: &LiveStats, dt_ns: u64, wall_time_ns: i64) -> Self {
        let p = l.platform;
        Self {
            platform_state: p.map_or(NO_PLATFORM, |p| p.state),
            wall_time_ns,
            dt_ns,
            next_tick: l.next_tick,
            ticks: l.ticks,
            late: l.late,
            overruns: l.overruns,
            dropped: l.dropped,
            sink_overflows: l.sink_overflows,
            event_overflows: l.event_overflows,
            rejected_commands: l.rejected_commands,
            faults: l.faults,
            wake_ns: l.wake_ns,
            compute_ns: l.compute_ns,
            limited_ticks: p.map_or(0, |p| p.stats.limited_ticks),
            park_bound_ns: p.map_or(0, |p| p.park_bound_ns),
            estop_bound_ns: p.map_or(0, |p| p.estop_bound_ns),
            ..*self
        }
    }

    /// The model.
    pub fn model(&self) -> String {
        nul_padded_text(&self.model)
    }

    /// The profile's source.
    pub fn profile(&self) -> String {
        nul_padded_text(&self.profile)
    }

    /// The program names.
    pub fn programs(&self) -> Vec<String> {
        let n = (self.program_count as usize).min(MAX_STATUS_PROGRAMS);
        self.programs[..n]
            .iter()
            .map(|p| nul_padded_text(p))
            .collect()
    }
}

/// The driver's status publisher (owned by the control thread).
pub struct StatusPublisher {
    publisher: Publisher<ipc::Service, StatusRecord, ()>,
}

impl StatusPublisher {
    /// Creates the service (history 1) and its one publisher.
    pub fn create(node: &Node<ipc::Service>) -> Result<Self, IoxError> {
        let name = service_name(STATUS_SERVICE)?;
        let publisher = node
            .service_builder(&name)
            .publish_subscribe::<StatusRecord>()
            .max_publishers(1)
            .max_subscribers(MAX_SUBSCRIBERS)
            .subscriber_max_buffer_size(4)
            .history_size(1)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(err(format!("service {STATUS_SERVICE}")))?
            .publisher_builder()
            .max_loaned_samples(2)
            .create()
            .map_err(err(format!("publisher on {STATUS_SERVICE}")))?;
        Ok(Self { publisher })
    }

    /// Publishes `s`.
    pub fn publish(&self, s: &StatusRecord) -> Result<(), IoxError> {
        self.publisher
            .send_copy(*s)
            .map(|_| ())
            .map_err(err(format!("sending on {STATUS_SERVICE}")))
    }
}

/// A console's subscriber to the status.
pub struct StatusSubscriber {
    subscriber: Subscriber<ipc::Service, StatusRecord, ()>,
}

impl StatusSubscriber {
    /// Opens the driver's service (fails when no driver runs).
    pub fn open(node: &Node<ipc::Service>) -> Result<Self, IoxError> {
        let name = service_name(STATUS_SERVICE)?;
        let subscriber = node
            .service_builder(&name)
            .publish_subscribe::<StatusRecord>()
            .open()
            .map_err(err(format!("service {STATUS_SERVICE}")))?
            .subscriber_builder()
            .create()
            .map_err(err(format!("subscriber on {STATUS_SERVICE}")))?;
        Ok(Self { subscriber })
    }

    /// The newest status received since the last call, if any.
    pub fn latest(&self) -> Result<Option<StatusRecord>, IoxError> {
        let mut last = None;
        while let Some(s) = self
            .subscriber
            .receive()
            .map_err(err(format!("receiving from {STATUS_SERVICE}")))?
        {
            last = Some(*s.payload());
        }
        Ok(last)
    }
}
