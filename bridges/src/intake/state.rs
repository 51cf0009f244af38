//! The intake's data: its configuration, statistics and state (the
//! methods are in `mod.rs`, `check.rs`, `rate.rs` and `records.rs`).

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::AtomicU64;

use rt_core::command::CommandSender;
use rt_core::time::tick_at_or_after;

/// A program the profile defines.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedProgram {
    /// Name.
    pub name: String,
    /// Shot times from its start, ns.
    pub offsets_ns: Vec<u64>,
    /// The model's laying it fires at (0: the profile's), and that laying's
    /// elevation when it has its own, rad.
    pub laying: u8,
    /// Elevation of its laying, if not the profile's, rad.
    pub elevation_rad: Option<f64>,
}

/// Limits and context of the intake.
#[derive(Clone, Debug)]
pub struct IntakeConfig {
    /// Tick length, ns.
    pub dt_ns: u64,
    /// The run's last tick.
    pub last_tick: u64,
    /// The profile's programs.
    pub programs: Vec<NamedProgram>,
    /// The launcher elevation the model is built for, rad.
    pub elevation_rad: f64,
    /// Largest accepted difference to it, rad.
    pub elevation_tolerance_rad: f64,
    /// Commands per second taken.
    pub rate_per_s: u32,
    /// Commands taken back to back.
    pub burst: u32,
    /// Ticks between the loop's progress and the start of a relative command.
    pub lead_ticks: u64,
    /// First executive command id the intake hands out (ids below are the
    /// driver's own, e.g. `--fire-at`).
    pub first_id: u64,
    /// The model's check of `SET_ISOLATION` settings (`None`: the model has
    /// no vibro-isolation, and every one is refused).
    pub isolation: Option<IsolationCheck>,
}

/// The check's function: `Err` says what is wrong.
pub type IsolationCheckFn =
    dyn Fn(&rt_core::command::IsolationSetting) -> Result<(), String> + Send + Sync;

/// A check of `SET_ISOLATION` settings, run on the intake's thread (it may
/// allocate).
#[derive(Clone)]
pub struct IsolationCheck(pub std::sync::Arc<IsolationCheckFn>);

impl std::fmt::Debug for IsolationCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("IsolationCheck")
    }
}

impl IntakeConfig {
    /// Defaults for a run: 1000 commands/s, burst 100, 0.5° elevation
    /// tolerance, relative commands start 5 ms (at least 2 ticks) ahead.
    pub fn new(dt_ns: u64, last_tick: u64, elevation_rad: f64) -> Self {
        Self {
            dt_ns,
            last_tick,
            programs: Vec::new(),
            elevation_rad,
            elevation_tolerance_rad: 0.5_f64.to_radians(),
            rate_per_s: 1000,
            burst: 100,
            lead_ticks: tick_at_or_after(5_000_000, dt_ns).max(2),
            first_id: 1,
            isolation: None,
        }
    }
}

/// Counters of the intake.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntakeStats {
    /// Records received.
    pub received: u64,
    /// Records passed to the executive (a program counts once).
    pub forwarded: u64,
    /// Records rejected here, for any reason (rate limits included).
    pub rejected: u64,
    /// Of those, rejected by the rate limit.
    pub rate_limited: u64,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Origin {
    pub(super) sender: u64,
    pub(super) request_id: u64,
    pub(super) kind: u32,
    pub(super) shot: u32,
    pub(super) shots: u32,
}

/// The intake. See the module documentation.
pub struct Intake {
    pub(super) cfg: IntakeConfig,
    pub(super) tx: CommandSender,
    pub(super) progress: Arc<AtomicU64>,
    pub(super) next_id: u64,
    pub(super) inflight: HashMap<u64, Origin>,
    /// The driver's own commands (ids below `first_id`) not yet final.
    pub(super) own_pending: usize,
    pub(super) buckets: HashMap<u64, Bucket>,
    pub(super) window_start_ns: u64,
    pub(super) window_limited: u64,
    pub(super) stats: IntakeStats,
}

/// One sender's token bucket.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bucket {
    pub(super) tokens: f64,
    pub(super) last_ns: u64,
}
