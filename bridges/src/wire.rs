//! Fixed-layout records that cross process boundaries over iceoryx2: the
//! command a client sends to the driver, and the event the driver publishes
//! about it. Both are `#[repr(C)]`, without pointers, with a version field and
//! an explicit iceoryx2 type name; their C and Python twins are in
//! `bridges/include/launchsim.h` and `bridges/python/launchsim_types.py`
//! (kept equal by `tests/layout.rs`).
//!
//! `CommandRecord` (408 bytes, alignment 8):
//!
//! | offset | field | type | meaning |
//! | --- | --- | --- | --- |
//! | 0 | `version` | u32 | [`COMMAND_RECORD_VERSION`] |
//! | 4 | `kind` | u32 | [`command_kind`] |
//! | 8 | `sender` | u64 | sender-chosen id of the client, echoed in events |
//! | 16 | `request_id` | u64 | sender-chosen id of this request, echoed in events |
//! | 24 | `timing` | u32 | [`timing`]: now, at a sim time, after a delay |
//! | 28 | `flags` | u32 | [`command_flags`] |
//! | 32 | `time_ns` | i64 | sim time (`AT`) or delay (`AFTER`), ns; ignored for `NOW` |
//! | 40 | `elevation_rad` | f64 | launcher elevation the sender fires at, if `HAS_ELEVATION` |
//! | 48 | `shot_count` | u32 | shots in `shot_offsets_ns` (inline program) |
//! | 52 | `reserved` | u32 | zero |
//! | 56 | `shot_offsets_ns` | i64\[40\] | inline program: shot times from its start, ns |
//! | 376 | `program_name` | u8\[32\] | named program of the profile, NUL-padded UTF-8 |
//!
//! `EventRecord` (256 bytes, alignment 8):
//!
//! | offset | field | type | meaning |
//! | --- | --- | --- | --- |
//! | 0 | `version` | u32 | [`EVENT_RECORD_VERSION`] |
//! | 4 | `kind` | u32 | [`event_kind`] |
//! | 8 | `seq` | u64 | 1, 2, 3, … per driver run: a gap means lost events |
//! | 16 | `tick` | u64 | tick the event refers to |
//! | 24 | `sim_time_ns` | u64 | `tick · dt` |
//! | 32 | `wall_time_ns` | i64 | system clock when the driver published it |
//! | 40 | `sender` | u64 | the command's sender (0: the driver itself) |
//! | 48 | `request_id` | u64 | the command's request id |
//! | 56 | `command_kind` | u32 | [`command_kind`] of the command, 0 if none |
//! | 60 | `reason` | u32 | [`reason`] for rejections, [`state`] for state events, [`fault`] for faults, [`parked`] for parks |
//! | 64 | `count` | u64 | dropped ticks, rejected commands in a flood summary, lost items of an overflow, the laying of an applied launch (0: the profile's), the ticks a park or e-stop took, … |
//! | 72 | `shot` | u32 | shot index within the command's program (0 for single shots) |
//! | 76 | `shots` | u32 | shots in the command's program (1 for single shots) |
//! | 80 | `tube` | u32 | round events: the tube (1-40); 0 otherwise |
//! | 84 | `offset_ns` | u32 | round events: when in the tick the round left, ns after the tick's start (ticks are at most 50 ms); 0 otherwise |
//! | 88 | `elevation_rad` | f64 | round events: the tube's elevation at exit, rad |
//! | 96 | `traverse_rad` | f64 | round events: the tube's traverse at exit, rad, positive right |
//! | 104 | `range_m` | f64 | `ROUND_IMPACT`: range along the laid direction, m |
//! | 112 | `deviation_m` | f64 | `ROUND_IMPACT`: lateral deviation from it, m, positive right |
//! | 120 | `time_of_flight_s` | f64 | `ROUND_IMPACT`: exit to impact, s |
//! | 128 | `muzzle_velocity_m_s` | f64 | round events: the round's speed relative to the barrel at exit, m/s (0: not computed by the model) |
//! | 136 | `peak_pressure_pa` | f64 | round events: peak chamber pressure of the shot, Pa (0: none) |
//! | 144 | `time_in_bore_s` | f64 | round events: ignition to exit, s (0: not modelled) |
//! | 152 | `reserved` | f64 | zero |
//! | 160 | `text` | u8\[96\] | human-readable description, NUL-padded UTF-8 (truncated at a character boundary) |
//!
//! Round events (`ROUND_EXIT`, `ROUND_IMPACT`) carry the round's place in
//! the salvo since the last reset in `shot`; their f64 fields and
//! `offset_ns` are 0 in every other kind.
//!
//! Version 3 (`launchsim_EventRecord_v3`) turned version 2's `reserved: u32`
//! at 84 into `offset_ns`, added the three in-bore fields and a reserved f64
//! at 128 … 159, and shortened `text` from 128 to 96 bytes; the size stays
//! 256 bytes.

use iceoryx2::prelude::ZeroCopySend;

/// Sender id of commands from the ROS 2 topic `~/command` in events.
pub const ROS_TOPIC_SENDER: u64 = 0x524f_5332_0000_0001;

/// Layout version of [`CommandRecord`].
pub const COMMAND_RECORD_VERSION: u32 = 1;
/// Layout version of [`EventRecord`].
pub const EVENT_RECORD_VERSION: u32 = 3;
/// iceoryx2 type name of [`CommandRecord`].
pub const COMMAND_RECORD_TYPE_NAME: &str = "launchsim_CommandRecord_v1";
/// iceoryx2 type name of [`EventRecord`].
pub const EVENT_RECORD_TYPE_NAME: &str = "launchsim_EventRecord_v3";
/// Most shots of one program (BM-21: 40 tubes, seed README).
pub const MAX_PROGRAM_SHOTS: usize = 40;
/// Length of a program name, bytes.
pub const PROGRAM_NAME_LEN: usize = 32;
/// Length of an event's text, bytes.
pub const EVENT_TEXT_LEN: usize = 96;

/// Values of [`CommandRecord::kind`].
pub mod command_kind {
    /// Fire one launch.
    pub const FIRE: u32 = 1;
    /// Abort: cancel every pending fire and stop launch programs.
    pub const ABORT: u32 = 2;
    /// Reset the model to rest.
    pub const RESET: u32 = 3;
    /// Fire a program: the inline `shot_offsets_ns`, or the profile's program named `program_name`.
    pub const PROGRAM: u32 = 4;
    /// Replay only: hold the current frame.
    pub const PAUSE: u32 = 5;
    /// Replay only: go on from where it was paused.
    pub const RESUME: u32 = 6;
    /// Replay only, while paused: publish the next frame.
    pub const STEP: u32 = 7;
    /// Platform: parked → engaging (ramp to neutral) → active.
    pub const ENGAGE: u32 = 8;
    /// Platform: → parking (to neutral, then down) → parked.
    pub const PARK: u32 = 9;
    /// Platform emergency stop: like park, applied first at its tick;
    /// engage is refused until parked.
    pub const ESTOP: u32 = 10;
    /// The model's vibro-isolation (the WW-4's mounts): the mode in
    /// `shot_count` (0 passive, 1 active, 2 off-faulted) and, with
    /// [`super::command_flags::HAS_GAINS`], the gains `k_s1` front, `k_s1`
    /// rear, `k_s2` front, `k_s2` rear as `f64` bit patterns in
    /// `shot_offsets_ns[0..4]`. Its `APPLIED` event carries the mode in
    /// `count`, `shot` 1 if the gains were set, and the gains in
    /// `elevation_rad`, `traverse_rad`, `range_m`, `deviation_m` (in that
    /// order; for `resim`).
    pub const SET_ISOLATION: u32 = 11;
    /// An output's report on its platform controller (issue 18). Never a
    /// command a client may send (the intake refuses it as unknown): only
    /// its `APPLIED` events carry it, with the output's index in `count`
    /// and, in `shot`, the health (bits 0-7: 0 waiting, 1 ready, 2 fault)
    /// and the cause (bits 8-15, `rt_core::cueing::OutputCause`), for
    /// `resim`.
    pub const OUTPUT: u32 = 12;
}

/// Values of [`CommandRecord::timing`].
pub mod timing {
    /// At the next tick.
    pub const NOW: u32 = 0;
    /// At sim time `time_ns`.
    pub const AT: u32 = 1;
    /// `time_ns` after the driver received it.
    pub const AFTER: u32 = 2;
}

/// Bits of [`CommandRecord::flags`].
pub mod command_flags {
    /// `elevation_rad` is set.
    pub const HAS_ELEVATION: u32 = 1 << 0;
    /// `SET_ISOLATION`: the gains are in `shot_offsets_ns[0..4]`.
    pub const HAS_GAINS: u32 = 1 << 1;
}

/// Values of [`EventRecord::kind`].
pub mod event_kind {
    /// Scheduled: will take effect at `tick`.
    pub const ACCEPTED: u32 = 1;
    /// Took effect at `tick` (for fires: the launch happened).
    pub const APPLIED: u32 = 2;
    /// Rejected; `reason` and `text` say why.
    pub const REJECTED: u32 = 3;
    /// A scheduled fire was cancelled by an abort or reset.
    pub const CANCELLED: u32 = 4;
    /// A non-finite model value was caught; the model was reset to rest.
    pub const FAULT: u32 = 5;
    /// `count` ticks from `tick` were dropped.
    pub const DROPPED: u32 = 6;
    /// The driver changed state (`reason` is a [`super::state`] value).
    pub const STATE: u32 = 7;
    /// `count` commands were rejected without an event each (flood protection).
    pub const FLOOD: u32 = 8;
    /// `count` items were not taken by a handoff (named in `text`) since the
    /// last such event: data of a consumer (recorder, ROS 2, …) was lost.
    pub const OVERFLOW: u32 = 9;
    /// A round left its tube during `tick`, `offset_ns` after its start:
    /// `shot` is its place in the salvo, `tube`, `elevation_rad`,
    /// `traverse_rad` the tube's at exit, `muzzle_velocity_m_s`,
    /// `peak_pressure_pa`, `time_in_bore_s` the shot's (0 where the model
    /// does not compute them).
    pub const ROUND_EXIT: u32 = 10;
    /// That round's flight to impact, computed off the loop: as
    /// `ROUND_EXIT` plus `range_m`, `deviation_m`, `time_of_flight_s`.
    pub const ROUND_IMPACT: u32 = 11;
    /// The motion platform reached parked after a park, an e-stop or a
    /// watchdog park: [`reason`] says which ([`parked`]), `count` the ticks
    /// from its command to parked, the text the time and the profile's bound.
    pub const PARKED: u32 = 12;
    /// An automatic weapon's cycle stopped during `tick` (the burst ended):
    /// [`reason`] is a [`super::stoppage`] value, `shot` the round.
    pub const STOPPAGE: u32 = 13;
    /// A physical end stop was struck during `tick`, `offset_ns` after its
    /// start: [`reason`] is a [`super::stop`] value, the text names it
    /// with the closing speed.
    pub const STOP_STRUCK: u32 = 14;
    /// A step of an automatic weapon's cycle during `tick`, `offset_ns`
    /// after its start: [`reason`] is a [`super::mechanism`] value, `shot`
    /// the round; `time_in_bore_s` holds a closing's cycle (ignition to the
    /// next round's readiness, s).
    pub const MECHANISM: u32 = 15;
}

/// Values of [`EventRecord::reason`] for `MECHANISM` events.
pub mod mechanism {
    /// The bolt closed: the round's cycle is over.
    pub const BOLT_CLOSED: u32 = 1;
    /// The returning bolt fed the next round.
    pub const ROUND_FED: u32 = 2;
}

/// Values of [`EventRecord::reason`] for `STOP_STRUCK` events.
pub mod stop {
    /// The front isolation mount's travel (WW-4).
    pub const MOUNT_FRONT: u32 = 1;
    /// The rear isolation mount's travel (WW-4).
    pub const MOUNT_REAR: u32 = 2;
    /// The bolt's rear stop (AGS-17).
    pub const BOLT_REAR: u32 = 3;
}

/// Values of [`EventRecord::reason`] for `STOPPAGE` events.
pub mod stoppage {
    /// The projectile did not leave the bore.
    pub const PROJECTILE_STUCK: u32 = 1;
    /// The returning bolt stalled before it closed.
    pub const BOLT_STALLED: u32 = 2;
    /// The recoil was too short to feed the next round.
    pub const SHORT_RECOIL: u32 = 3;
}

/// Values of [`EventRecord::reason`] for rejections.
pub mod reason {
    /// Not a rejection.
    pub const NONE: u32 = 0;
    /// Unknown version or kind, bad field values, bad text.
    pub const MALFORMED: u32 = 1;
    /// A time before the current tick.
    pub const IN_THE_PAST: u32 = 2;
    /// A time after the run's last tick.
    pub const BEYOND_END: u32 = 3;
    /// A negative, non-finite or oversized time.
    pub const BAD_TIME: u32 = 4;
    /// A non-finite or out-of-range elevation.
    pub const BAD_ANGLE: u32 = 5;
    /// The program name is not one of the profile's programs.
    pub const UNKNOWN_PROGRAM: u32 = 6;
    /// The table of scheduled commands is full.
    pub const PENDING_FULL: u32 = 7;
    /// The model refused (e.g. too many launch forces at once).
    pub const MODEL_REFUSED: u32 = 8;
    /// More commands per second than the intake takes.
    pub const RATE_LIMITED: u32 = 9;
    /// The queue into the loop was full.
    pub const QUEUE_FULL: u32 = 10;
    /// The driver is stopping and takes no more commands.
    pub const STOPPING: u32 = 11;
    /// The motion platform refused (engage during an e-stop, invalid motion, no platform).
    pub const PLATFORM_REFUSED: u32 = 12;
}

/// Values of [`EventRecord::reason`] for [`event_kind::STATE`].
pub mod state {
    /// The driver runs and takes commands.
    pub const RUNNING: u32 = 1;
    /// The driver is stopping; no more commands are taken.
    pub const STOPPING: u32 = 2;
}

/// Values of [`EventRecord::reason`] for [`event_kind::PARKED`].
pub mod parked {
    /// A park command.
    pub const PARK: u32 = 1;
    /// An e-stop.
    pub const ESTOP: u32 = 2;
    /// The watchdog (invalid motion input or dropped ticks).
    pub const WATCHDOG: u32 = 3;
    /// The gate refused a planned engage step (never seen).
    pub const ENGAGE_REFUSED: u32 = 4;
}

/// Values of [`EventRecord::reason`] for [`event_kind::FAULT`].
pub mod fault {
    /// The model's output was not finite.
    pub const NON_FINITE_OUTPUT: u32 = 1;
    /// The model's state was not finite.
    pub const NON_FINITE_STATE: u32 = 2;
}

/// A command to the driver. See the module documentation for the layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("launchsim_CommandRecord_v1")]
pub struct CommandRecord {
    /// [`COMMAND_RECORD_VERSION`].
    pub version: u32,
    /// [`command_kind`].
    pub kind: u32,
    /// The client's id.
    pub sender: u64,
    /// This request's id.
    pub request_id: u64,
    /// [`timing`].
    pub timing: u32,
    /// [`command_flags`].
    pub flags: u32,
    /// Sim time or delay, ns.
    pub time_ns: i64,
    /// Elevation, rad (with `HAS_ELEVATION`).
    pub elevation_rad: f64,
    /// Inline program length.
    pub shot_count: u32,
    /// Zero.
    pub reserved: u32,
    /// Inline program shot times from its start, ns.
    pub shot_offsets_ns: [i64; MAX_PROGRAM_SHOTS],
    /// Named program, NUL-padded.
    pub program_name: [u8; PROGRAM_NAME_LEN],
}

impl CommandRecord {
    /// A command of `kind` at `timing`/`time_ns`, everything else empty.
    pub fn new(kind: u32, sender: u64, request_id: u64, timing: u32, time_ns: i64) -> Self {
        Self {
            version: COMMAND_RECORD_VERSION,
            kind,
            sender,
            request_id,
            timing,
            flags: 0,
            time_ns,
            elevation_rad: 0.0,
            shot_count: 0,
            reserved: 0,
            shot_offsets_ns: [0; MAX_PROGRAM_SHOTS],
            program_name: [0; PROGRAM_NAME_LEN],
        }
    }

    /// The program name, if set and valid UTF-8.
    pub fn program_name(&self) -> Result<&str, std::str::Utf8Error> {
        let end = self
            .program_name
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(PROGRAM_NAME_LEN);
        std::str::from_utf8(&self.program_name[..end])
    }

    /// Sets the program name, truncated at a character boundary to fit.
    pub fn set_program_name(&mut self, name: &str) {
        self.program_name = [0; PROGRAM_NAME_LEN];
        copy_truncated(name, &mut self.program_name);
    }
}

/// An event from the driver. See the module documentation for the layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("launchsim_EventRecord_v3")]
pub struct EventRecord {
    /// [`EVENT_RECORD_VERSION`].
    pub version: u32,
    /// [`event_kind`].
    pub kind: u32,
    /// Sequence number from 1.
    pub seq: u64,
    /// Tick.
    pub tick: u64,
    /// Sim time of `tick`, ns.
    pub sim_time_ns: u64,
    /// System clock at publication, ns since the Unix epoch.
    pub wall_time_ns: i64,
    /// The command's sender.
    pub sender: u64,
    /// The command's request id.
    pub request_id: u64,
    /// [`command_kind`] or 0.
    pub command_kind: u32,
    /// [`reason`], [`state`] or [`fault`].
    pub reason: u32,
    /// A count (dropped ticks, flood rejections).
    pub count: u64,
    /// Shot index within the program.
    pub shot: u32,
    /// Shots in the program.
    pub shots: u32,
    /// Round events: the tube, from 1.
    pub tube: u32,
    /// Round events: when in `tick` the round left, ns after the tick's start.
    pub offset_ns: u32,
    /// Round events: the tube's elevation at exit, rad.
    pub elevation_rad: f64,
    /// Round events: the tube's traverse at exit, rad, positive right.
    pub traverse_rad: f64,
    /// `ROUND_IMPACT`: range along the laid direction, m.
    pub range_m: f64,
    /// `ROUND_IMPACT`: deviation from the laid direction, m, positive right.
    pub deviation_m: f64,
    /// `ROUND_IMPACT`: time of flight, s.
    pub time_of_flight_s: f64,
    /// Round events: the round's speed relative to the barrel at exit, m/s
    /// (0: the model does not compute it).
    pub muzzle_velocity_m_s: f64,
    /// Round events: peak chamber pressure of the shot, Pa (0: none).
    pub peak_pressure_pa: f64,
    /// Round events: time from ignition to exit, s (0: not modelled).
    pub time_in_bore_s: f64,
    /// Zero.
    pub reserved: f64,
    /// Description, NUL-padded.
    pub text: [u8; EVENT_TEXT_LEN],
}

impl Default for EventRecord {
    fn default() -> Self {
        Self {
            version: EVENT_RECORD_VERSION,
            kind: 0,
            seq: 0,
            tick: 0,
            sim_time_ns: 0,
            wall_time_ns: 0,
            sender: 0,
            request_id: 0,
            command_kind: 0,
            reason: reason::NONE,
            count: 0,
            shot: 0,
            shots: 0,
            tube: 0,
            offset_ns: 0,
            elevation_rad: 0.0,
            traverse_rad: 0.0,
            range_m: 0.0,
            deviation_m: 0.0,
            time_of_flight_s: 0.0,
            muzzle_velocity_m_s: 0.0,
            peak_pressure_pa: 0.0,
            time_in_bore_s: 0.0,
            reserved: 0.0,
            text: [0; EVENT_TEXT_LEN],
        }
    }
}

impl EventRecord {
    /// The text, up to its first NUL (invalid UTF-8 replaced).
    pub fn text(&self) -> String {
        nul_padded_text(&self.text)
    }

    /// Sets the text, truncated at a character boundary to fit.
    pub fn set_text(&mut self, text: &str) {
        self.text = [0; EVENT_TEXT_LEN];
        copy_truncated(text, &mut self.text);
    }

    /// Name of the event kind.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            event_kind::ACCEPTED => "accepted",
            event_kind::APPLIED => "applied",
            event_kind::REJECTED => "rejected",
            event_kind::CANCELLED => "cancelled",
            event_kind::FAULT => "fault",
            event_kind::DROPPED => "dropped",
            event_kind::STATE => "state",
            event_kind::FLOOD => "flood",
            event_kind::OVERFLOW => "overflow",
            event_kind::ROUND_EXIT => "round-exit",
            event_kind::ROUND_IMPACT => "round-impact",
            event_kind::PARKED => "parked",
            event_kind::STOPPAGE => "stoppage",
            event_kind::STOP_STRUCK => "stop-struck",
            event_kind::MECHANISM => "mechanism",
            _ => "unknown",
        }
    }
}

impl EventRecord {
    /// What the event is about, for a listing beside [`Self::kind_name`]:
    /// the command of a command's event, and for the others the value of
    /// their `reason` (the state, the stoppage, the stop, the mechanism's
    /// step, the park's cause, the fault) or what `count` counts.
    pub fn subject(&self) -> String {
        let r = self.reason;
        let named = |names: &[&'static str]| {
            r.checked_sub(1)
                .and_then(|i| names.get(i as usize))
                .map_or_else(|| format!("reason-{r}"), |n| n.to_string())
        };
        match self.kind {
            event_kind::ACCEPTED
            | event_kind::APPLIED
            | event_kind::REJECTED
            | event_kind::CANCELLED => command_kind_name(self.command_kind).to_string(),
            event_kind::STATE => named(&["running", "stopping"]),
            event_kind::FAULT => named(&["non-finite-output", "non-finite-state"]),
            event_kind::PARKED => named(&["park", "estop", "watchdog", "engage-refused"]),
            event_kind::STOPPAGE => named(&["projectile-stuck", "bolt-stalled", "short-recoil"]),
            event_kind::STOP_STRUCK => named(&["mount-front", "mount-rear", "bolt-rear"]),
            event_kind::MECHANISM => named(&["bolt-closed", "round-fed"]),
            event_kind::DROPPED => format!("{}-ticks", self.count),
            event_kind::FLOOD | event_kind::OVERFLOW => format!("{}-items", self.count),
            event_kind::ROUND_EXIT | event_kind::ROUND_IMPACT => format!("round-{}", self.shot),
            _ => "-".to_string(),
        }
    }
}

/// The wire code of an executive command kind.
pub fn command_kind_code(kind: rt_core::CommandKind) -> u32 {
    use rt_core::CommandKind as K;
    match kind {
        K::Fire | K::FireLaid(_) => command_kind::FIRE,
        K::Abort => command_kind::ABORT,
        K::Reset => command_kind::RESET,
        K::Engage => command_kind::ENGAGE,
        K::Park => command_kind::PARK,
        K::EStop => command_kind::ESTOP,
        K::SetIsolation(_) => command_kind::SET_ISOLATION,
        K::Output(_) => command_kind::OUTPUT,
    }
}

/// The `shot` field of an `OUTPUT` command's `APPLIED` event.
pub fn output_event_shot(c: rt_core::cueing::OutputChange) -> u32 {
    u32::from(c.health.code()) | (c.cause as u32) << 8
}

/// The output report of an `OUTPUT` command's `APPLIED` event (`None`: codes
/// this build does not know).
pub fn output_of_event(count: u64, shot: u32) -> Option<rt_core::cueing::OutputChange> {
    use rt_core::cueing::{OutputCause, OutputChange, OutputHealth};
    Some(OutputChange {
        output: u8::try_from(count).ok()?,
        health: OutputHealth::of_code((shot & 0xFF) as u8)?,
        cause: OutputCause::of_code((shot >> 8 & 0xFF) as u8)?,
    })
}

impl CommandRecord {
    /// A `SET_ISOLATION` command: `mode` and, if given, the gains (`k_s1`
    /// front, rear, `k_s2` front, rear).
    pub fn set_isolation(
        sender: u64,
        request_id: u64,
        timing: u32,
        time_ns: i64,
        setting: rt_core::command::IsolationSetting,
    ) -> Self {
        let mut r = Self::new(
            command_kind::SET_ISOLATION,
            sender,
            request_id,
            timing,
            time_ns,
        );
        r.shot_count = u32::from(setting.mode);
        if let Some(g) = setting.gains_bits {
            r.flags |= command_flags::HAS_GAINS;
            for (slot, bits) in r.shot_offsets_ns.iter_mut().zip(g) {
                *slot = bits as i64;
            }
        }
        r
    }

    /// The setting of a `SET_ISOLATION` command (`None`: a mode code no
    /// `u8` holds).
    pub fn isolation(&self) -> Option<rt_core::command::IsolationSetting> {
        let mode = u8::try_from(self.shot_count).ok()?;
        let gains = (self.flags & command_flags::HAS_GAINS != 0)
            .then(|| std::array::from_fn(|k| self.shot_offsets_ns[k] as u64));
        Some(rt_core::command::IsolationSetting {
            mode,
            gains_bits: gains,
        })
    }
}

/// The setting an `APPLIED` `SET_ISOLATION` event carries (see
/// [`command_kind::SET_ISOLATION`]): mode, gains flag, the four gains.
pub fn isolation_of_event(
    mode: u64,
    with_gains: bool,
    gains: [f64; 4],
) -> rt_core::command::IsolationSetting {
    rt_core::command::IsolationSetting {
        mode: mode.min(u8::MAX as u64) as u8,
        gains_bits: with_gains.then(|| gains.map(f64::to_bits)),
    }
}

/// The executive command kind of a wire code (a program is fires); `None`
/// for replay-only and unknown codes.
pub fn command_kind_of(code: u32) -> Option<rt_core::CommandKind> {
    use rt_core::CommandKind as K;
    Some(match code {
        command_kind::FIRE | command_kind::PROGRAM => K::Fire,
        command_kind::ABORT => K::Abort,
        command_kind::RESET => K::Reset,
        command_kind::ENGAGE => K::Engage,
        command_kind::PARK => K::Park,
        command_kind::ESTOP => K::EStop,
        _ => return None,
    })
}

/// Name of a command kind.
pub fn command_kind_name(kind: u32) -> &'static str {
    match kind {
        command_kind::FIRE => "fire",
        command_kind::ABORT => "abort",
        command_kind::RESET => "reset",
        command_kind::PROGRAM => "program",
        command_kind::PAUSE => "pause",
        command_kind::RESUME => "resume",
        command_kind::STEP => "step",
        command_kind::ENGAGE => "engage",
        command_kind::PARK => "park",
        command_kind::ESTOP => "estop",
        command_kind::SET_ISOLATION => "set-isolation",
        command_kind::OUTPUT => "output",
        _ => "unknown",
    }
}

/// NUL-padded UTF-8 up to its first NUL (invalid UTF-8 replaced).
pub(crate) fn nul_padded_text(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).into_owned()
}

pub(crate) fn copy_truncated(s: &str, out: &mut [u8]) {
    let mut n = s.len().min(out.len());
    while !s.is_char_boundary(n) {
        n -= 1;
    }
    out[..n].copy_from_slice(&s.as_bytes()[..n]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{align_of, offset_of, size_of};

    #[test]
    fn layouts_match_the_documented_tables() {
        assert_eq!(offset_of!(CommandRecord, time_ns), 32);
        assert_eq!(offset_of!(CommandRecord, elevation_rad), 40);
        assert_eq!(offset_of!(CommandRecord, shot_offsets_ns), 56);
        assert_eq!(offset_of!(CommandRecord, program_name), 376);
        assert_eq!(size_of::<CommandRecord>(), 408);
        assert_eq!(align_of::<CommandRecord>(), 8);
        assert_eq!(offset_of!(EventRecord, count), 64);
        assert_eq!(offset_of!(EventRecord, shot), 72);
        assert_eq!(offset_of!(EventRecord, tube), 80);
        assert_eq!(offset_of!(EventRecord, offset_ns), 84);
        assert_eq!(offset_of!(EventRecord, elevation_rad), 88);
        assert_eq!(offset_of!(EventRecord, traverse_rad), 96);
        assert_eq!(offset_of!(EventRecord, range_m), 104);
        assert_eq!(offset_of!(EventRecord, deviation_m), 112);
        assert_eq!(offset_of!(EventRecord, time_of_flight_s), 120);
        assert_eq!(offset_of!(EventRecord, muzzle_velocity_m_s), 128);
        assert_eq!(offset_of!(EventRecord, peak_pressure_pa), 136);
        assert_eq!(offset_of!(EventRecord, time_in_bore_s), 144);
        assert_eq!(offset_of!(EventRecord, reserved), 152);
        assert_eq!(offset_of!(EventRecord, text), 160);
        assert_eq!(EVENT_TEXT_LEN, 96);
        assert_eq!(size_of::<EventRecord>(), 256);
        assert_eq!(align_of::<EventRecord>(), 8);
        // SAFETY: type_name only returns a static string.
        unsafe {
            assert_eq!(CommandRecord::type_name(), COMMAND_RECORD_TYPE_NAME);
            assert_eq!(EventRecord::type_name(), EVENT_RECORD_TYPE_NAME);
        }
    }

    #[test]
    fn every_event_kind_and_reason_has_a_name() {
        let ev = |kind: u32, reason: u32| EventRecord {
            kind,
            reason,
            command_kind: command_kind::FIRE,
            ..EventRecord::default()
        };
        for kind in 1..=event_kind::MECHANISM {
            let e = ev(kind, 1);
            assert_ne!(e.kind_name(), "unknown", "kind {kind}");
            let subject = e.subject();
            assert!(
                !subject.contains("unknown") && !subject.starts_with("reason-"),
                "kind {kind}: {subject}"
            );
        }
        for (kind, reasons) in [
            (event_kind::STATE, &[state::RUNNING, state::STOPPING][..]),
            (
                event_kind::STOPPAGE,
                &[
                    stoppage::PROJECTILE_STUCK,
                    stoppage::BOLT_STALLED,
                    stoppage::SHORT_RECOIL,
                ],
            ),
            (
                event_kind::STOP_STRUCK,
                &[stop::MOUNT_FRONT, stop::MOUNT_REAR, stop::BOLT_REAR],
            ),
            (
                event_kind::MECHANISM,
                &[mechanism::BOLT_CLOSED, mechanism::ROUND_FED],
            ),
            (
                event_kind::PARKED,
                &[
                    parked::PARK,
                    parked::ESTOP,
                    parked::WATCHDOG,
                    parked::ENGAGE_REFUSED,
                ],
            ),
            (
                event_kind::FAULT,
                &[fault::NON_FINITE_OUTPUT, fault::NON_FINITE_STATE],
            ),
        ] {
            let names: Vec<String> = reasons.iter().map(|&r| ev(kind, r).subject()).collect();
            assert!(names.iter().all(|n| !n.starts_with("reason-")), "{names:?}");
            let mut unique = names.clone();
            unique.dedup();
            assert_eq!(unique.len(), names.len(), "{names:?}");
        }
        assert_eq!(ev(event_kind::STOPPAGE, 3).subject(), "short-recoil");
        assert_eq!(ev(event_kind::STOPPAGE, 9).subject(), "reason-9");
        assert_eq!(ev(event_kind::APPLIED, 0).subject(), "fire");
    }

    #[test]
    fn text_is_truncated_at_a_char_boundary() {
        let mut e = EventRecord::default();
        let long = "é".repeat(100); // 200 bytes
        e.set_text(&long);
        assert_eq!(e.text(), "é".repeat(48));
        // A two-byte character across the end is dropped whole.
        e.set_text(&format!("{}é", "a".repeat(EVENT_TEXT_LEN - 1)));
        assert_eq!(e.text(), "a".repeat(EVENT_TEXT_LEN - 1));
        // What fits is kept as it is.
        e.set_text(&"b".repeat(EVENT_TEXT_LEN));
        assert_eq!(e.text(), "b".repeat(EVENT_TEXT_LEN));
        let mut c = CommandRecord::new(command_kind::PROGRAM, 1, 2, timing::NOW, 0);
        c.set_program_name("ripple");
        assert_eq!(c.program_name(), Ok("ripple"));
    }
}
