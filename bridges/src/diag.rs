//! The 1 Hz diagnostics snapshot: loop statistics, command intake counters
//! and every handoff's overflow count, as `/diagnostics` publishes it and
//! `launchsim run` prints it at the end.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rt_core::stats::LiveStats;

use crate::intake::IntakeStats;
use crate::ros::msgs::{DiagnosticArray, DiagnosticStatus, Header, KeyValue, Time};
use crate::ros::stats::RosStats;

/// `diagnostic_msgs/DiagnosticStatus` levels.
pub mod level {
    /// OK.
    pub const OK: u8 = 0;
    /// WARN.
    pub const WARN: u8 = 1;
    /// ERROR.
    pub const ERROR: u8 = 2;
}

/// One snapshot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// The loop's counters and percentiles.
    pub live: LiveStats,
    /// Command intake.
    pub intake: IntakeStats,
    /// (handoff name, items it could not take).
    pub overflows: Vec<(&'static str, u64)>,
    /// The recorder's health, when the run records.
    pub recorder: Option<RecorderStatus>,
    /// Each output to a platform controller (issue 18), in the run's order.
    pub outputs: Vec<OutputStatus>,
}

/// What an output thread tells `/diagnostics` about its controller.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OutputStatus {
    /// Its number in the run (1-based).
    pub number: u32,
    /// `NAME, KIND → WHERE`.
    pub what: String,
    /// `waiting`, `ready` or `fault`.
    pub health: String,
    /// Why (the cause's text), and the controller's last state.
    pub message: String,
    /// Packets sent.
    pub sent: u64,
    /// Sends that failed.
    pub send_failures: u64,
    /// Valid answers (outputs with answers).
    pub answers: u64,
    /// Malformed answers.
    pub malformed: u64,
    /// Faults so far.
    pub faults: u64,
}

/// Shared between an output thread (writes on change and every second;
/// beats every poll) and the control thread (reads at 1 Hz; watches the
/// beat every loop); never on the tick.
///
/// The beat is the output's watchdog from outside: an output thread that
/// stops polling (stalled, or stopped without a panic) cannot report its
/// own fault, so the control thread reports it for it
/// ([`OutputBoard::stalled_now`]) and tells it (`take_stalled`) so that it
/// reports its real health again when it resumes.
#[derive(Debug, Default)]
pub struct OutputBoard {
    status: Mutex<OutputStatus>,
    /// Monotonic ns of the last poll (0: not started).
    beat_ns: AtomicU64,
    /// No beat for this long is a stall, ns (0: not watched).
    stall_ns: AtomicU64,
    /// A stall was reported for the thread and not yet seen by it.
    stalled: AtomicBool,
    /// The thread finished (no beats expected).
    done: AtomicBool,
}

impl OutputBoard {
    /// Replaces the status.
    pub fn set(&self, s: OutputStatus) {
        if let Ok(mut g) = self.status.lock() {
            *g = s;
        }
    }

    /// The current status.
    pub fn get(&self) -> OutputStatus {
        self.status.lock().map(|g| g.clone()).unwrap_or_default()
    }

    /// Watches the beat: no beat for `stall_ns` is a stall.
    pub fn watch(&self, stall_ns: u64, now_ns: u64) {
        self.beat_ns.store(now_ns.max(1), Ordering::Release);
        self.stall_ns.store(stall_ns, Ordering::Release);
    }

    /// The output thread polled at `now_ns`.
    pub fn beat(&self, now_ns: u64) {
        self.beat_ns.store(now_ns.max(1), Ordering::Release);
    }

    /// The thread is done: no more beats.
    pub fn finished(&self) {
        self.done.store(true, Ordering::Release);
    }

    /// For the control thread: true once per stall, when the beat is older
    /// than the stall time (it then reports the output's fault).
    pub fn stalled_now(&self, now_ns: u64) -> bool {
        let stall = self.stall_ns.load(Ordering::Acquire);
        let beat = self.beat_ns.load(Ordering::Acquire);
        if stall == 0 || beat == 0 || self.done.load(Ordering::Acquire) {
            return false;
        }
        now_ns.saturating_sub(beat) > stall && !self.stalled.swap(true, Ordering::AcqRel)
    }

    /// For the output thread: whether a stall was reported for it since it
    /// last asked (then it reports its health again).
    pub fn take_stalled(&self) -> bool {
        self.stalled.swap(false, Ordering::AcqRel)
    }
}

/// An output's status: ERROR while faulted, WARN while waiting for the
/// controller, OK when ready.
fn output_status(o: &OutputStatus) -> DiagnosticStatus {
    DiagnosticStatus {
        level: match o.health.as_str() {
            "fault" => level::ERROR,
            "ready" => level::OK,
            _ => level::WARN,
        },
        name: format!("launchsim: output {}", o.number),
        message: format!("{}: {}", o.health, o.message),
        hardware_id: "launchsim".into(),
        values: vec![
            kv("output", &o.what),
            kv("health", &o.health),
            kv("packets sent", o.sent),
            kv("send failures", o.send_failures),
            kv("answers", o.answers),
            kv("malformed answers", o.malformed),
            kv("faults", o.faults),
        ],
    }
}

/// What the recorder thread tells the control thread (and so `/diagnostics`)
/// about itself: shared, written by the recorder, read at 1 Hz.
#[derive(Debug, Default)]
pub struct RecorderHealth {
    stopped: AtomicBool,
    write_errors: AtomicU64,
    frames_not_recorded: AtomicU64,
    reason: Mutex<String>,
}

/// A snapshot of [`RecorderHealth`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecorderStatus {
    /// The recording stopped before the run's end (its file is complete up
    /// to there).
    pub stopped: bool,
    /// Write errors so far.
    pub write_errors: u64,
    /// Frames that were not recorded because the recording had stopped.
    pub frames_not_recorded: u64,
    /// Why it stopped, or the first write error.
    pub reason: String,
}

impl RecorderHealth {
    /// The recording stopped, for `reason`.
    pub fn stop(&self, reason: &str) {
        self.set_reason(reason);
        self.stopped.store(true, Ordering::Release);
    }

    /// A write failed.
    pub fn write_error(&self, what: &str) {
        if self.write_errors.fetch_add(1, Ordering::AcqRel) == 0 {
            self.set_reason(what);
        }
    }

    /// A frame was not recorded (the recording had stopped).
    pub fn frame_not_recorded(&self) {
        self.frames_not_recorded.fetch_add(1, Ordering::Relaxed);
    }

    fn set_reason(&self, what: &str) {
        if let Ok(mut r) = self.reason.lock()
            && r.is_empty()
        {
            *r = what.to_string();
        }
    }

    /// The current state.
    pub fn status(&self) -> RecorderStatus {
        RecorderStatus {
            stopped: self.stopped.load(Ordering::Acquire),
            write_errors: self.write_errors.load(Ordering::Acquire),
            frames_not_recorded: self.frames_not_recorded.load(Ordering::Relaxed),
            reason: self.reason.lock().map(|r| r.clone()).unwrap_or_default(),
        }
    }
}

/// The recorder's status: ERROR once it stopped early or a write failed.
fn recorder_status(r: &RecorderStatus) -> DiagnosticStatus {
    let bad = r.stopped || r.write_errors > 0;
    DiagnosticStatus {
        level: if bad { level::ERROR } else { level::OK },
        name: "launchsim: recorder".into(),
        message: if r.stopped {
            format!(
                "recording stopped: {} ({} frames not recorded since)",
                r.reason, r.frames_not_recorded
            )
        } else if r.write_errors > 0 {
            format!("{} write error(s), the first: {}", r.write_errors, r.reason)
        } else {
            "recording".into()
        },
        hardware_id: "launchsim".into(),
        values: vec![
            kv("stopped", r.stopped),
            kv("write errors", r.write_errors),
            kv("frames not recorded", r.frames_not_recorded),
        ],
    }
}

fn kv(key: &str, value: impl ToString) -> KeyValue {
    KeyValue {
        key: key.to_string(),
        value: value.to_string(),
    }
}

fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1e3)
}

impl Diagnostics {
    /// The loop status: ERROR on faults, WARN on late, overrun or dropped ticks.
    pub fn loop_level(&self) -> (u8, String) {
        let l = &self.live;
        if l.faults > 0 {
            (
                level::ERROR,
                format!("{} fault(s): model reset to rest", l.faults),
            )
        } else if l.dropped > 0 || l.overruns > 0 || l.late > 0 {
            (
                level::WARN,
                format!(
                    "{} late, {} overrun, {} dropped tick(s)",
                    l.late, l.overruns, l.dropped
                ),
            )
        } else {
            (level::OK, "on time".to_string())
        }
    }

    /// The `DiagnosticArray` (statuses: loop, commands, handoffs, and the
    /// motion platform when the run has one).
    pub fn to_ros(&self, stamp: Time, ros: &RosStats) -> DiagnosticArray {
        let l = &self.live;
        let (lvl, msg) = self.loop_level();
        let loop_status = DiagnosticStatus {
            level: lvl,
            name: "launchsim: loop".into(),
            message: msg,
            hardware_id: "launchsim".into(),
            values: vec![
                kv("next tick", l.next_tick),
                kv("ticks", l.ticks),
                kv("late", l.late),
                kv("overruns", l.overruns),
                kv("dropped", l.dropped),
                kv("faults", l.faults),
                kv("wake-up latency p50 [us]", us(l.wake_ns[0])),
                kv("wake-up latency p99 [us]", us(l.wake_ns[1])),
                kv("wake-up latency p99.9 [us]", us(l.wake_ns[2])),
                kv("wake-up latency max [us]", us(l.wake_ns[3])),
                kv("tick compute p50 [us]", us(l.compute_ns[0])),
                kv("tick compute p99 [us]", us(l.compute_ns[1])),
                kv("tick compute max [us]", us(l.compute_ns[3])),
            ],
        };
        let i = &self.intake;
        let cmd_status = DiagnosticStatus {
            level: if i.rate_limited > 0 || l.rejected_commands > 0 {
                level::WARN
            } else {
                level::OK
            },
            name: "launchsim: commands".into(),
            message: format!(
                "{} received, {} rejected at intake ({} by the rate limit), {} by the loop",
                i.received, i.rejected, i.rate_limited, l.rejected_commands
            ),
            hardware_id: "launchsim".into(),
            values: vec![
                kv("received", i.received),
                kv("forwarded", i.forwarded),
                kv("rejected at intake", i.rejected),
                kv("rate limited", i.rate_limited),
                kv("rejected by the loop", l.rejected_commands),
                kv("ROS topic commands", ros.topic_commands),
                kv("ROS service calls", ros.service_calls),
            ],
        };
        // Frames: `sink_overflows` counts ticks whose frame some sink could
        // not take; the per-handoff counters in `overflows` break that down,
        // so only the former enters the total.
        let mut values = vec![
            kv(
                "loop ticks with a frame not taken (any sink)",
                l.sink_overflows,
            ),
            kv("loop events not taken", l.event_overflows),
            kv("ROS write failures", ros.write_failures),
            kv("ROS commands not taken", ros.command_overflows),
        ];
        values.extend(self.overflows.iter().map(|(n, v)| kv(n, v)));
        let total: u64 = l.sink_overflows
            + l.event_overflows
            + ros.command_overflows
            + self
                .overflows
                .iter()
                .filter(|(n, _)| n.starts_with("control:"))
                .map(|(_, v)| v)
                .sum::<u64>();
        let handoff_status = DiagnosticStatus {
            level: if total > 0 { level::WARN } else { level::OK },
            name: "launchsim: handoffs".into(),
            message: if total > 0 {
                format!("{total} item(s) not taken by a full handoff")
            } else {
                "no overflow".into()
            },
            hardware_id: "launchsim".into(),
            values,
        };
        DiagnosticArray {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            status: {
                let mut v = vec![loop_status, cmd_status, handoff_status];
                if let Some(p) = l.platform {
                    v.push(platform_status(&p));
                }
                if let Some(r) = &self.recorder {
                    v.push(recorder_status(r));
                }
                v.extend(self.outputs.iter().map(output_status));
                v
            },
        }
    }
}

/// The platform's status: ERROR if a step ever rested on what could not be
/// proven (an unproven step, a refused engage step), WARN while e-stopped or
/// after invalid motion input or a watchdog park, OK otherwise; with the
/// profile's park and e-stop bounds and the parks so far.
fn platform_status(p: &rt_core::stats::PlatformLive) -> DiagnosticStatus {
    let state = rt_core::cueing::PlatformState::name_of(p.state);
    let s = &p.stats;
    let lvl = if s.unproven > 0 || s.plan_refusals > 0 {
        level::ERROR
    } else if p.state == 4 || s.input_faults > 0 || s.watchdog_parks > 0 {
        level::WARN
    } else {
        level::OK
    };
    DiagnosticStatus {
        level: lvl,
        name: "launchsim: platform".into(),
        message: format!("{state}; gate limiting in {} tick(s)", s.limited_ticks),
        hardware_id: "launchsim".into(),
        values: vec![
            kv("state", state),
            kv("ticks limited by the gate", s.limited_ticks),
            kv("ticks with invalid motion input", s.input_faults),
            kv("watchdog parks", s.watchdog_parks),
            kv("unproven steps", s.unproven),
            kv("refused engage steps", s.plan_refusals),
            kv("park bound s", format_ns_as_s_plain(p.park_bound_ns)),
            kv("e-stop bound s", format_ns_as_s_plain(p.estop_bound_ns)),
            kv("parks and e-stops completed", s.parks),
            kv("longest park or e-stop ticks", s.longest_park_ticks),
        ],
    }
}

/// Events for every overflow counter that grew between two snapshots: one
/// `OVERFLOW` event per counter, naming it, with the number of items lost.
pub fn overflow_events(
    before: &[(&'static str, u64)],
    now: &[(&'static str, u64)],
    tick: u64,
) -> Vec<crate::wire::EventRecord> {
    let mut out = Vec::new();
    // Superseded snapshots are replaced by newer ones, not lost.
    for (name, v) in now.iter().filter(|(n, _)| !n.contains("superseded")) {
        let was = before
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0, |(_, w)| *w);
        if *v > was {
            let mut e = crate::wire::EventRecord {
                kind: crate::wire::event_kind::OVERFLOW,
                tick,
                count: v - was,
                ..crate::wire::EventRecord::default()
            };
            e.set_text(&format!("{} {name}", v - was));
            out.push(e);
        }
    }
    out
}

/// Nanoseconds as seconds, three decimals, without unit.
fn format_ns_as_s_plain(ns: u64) -> String {
    format!("{:.3}", ns as f64 * 1e-9)
}

#[cfg(test)]
mod board_tests {
    use super::OutputBoard;

    #[test]
    fn a_stall_is_reported_once_and_seen_by_the_thread() {
        let b = OutputBoard::default();
        assert!(!b.stalled_now(10_000_000_000), "not watched yet");
        b.watch(250_000_000, 1_000_000_000);
        b.beat(1_100_000_000);
        assert!(!b.stalled_now(1_300_000_000));
        assert!(b.stalled_now(1_400_000_000));
        assert!(!b.stalled_now(1_500_000_000), "once");
        assert!(b.take_stalled());
        assert!(!b.take_stalled());
        b.beat(1_600_000_000);
        assert!(!b.stalled_now(1_700_000_000));
        b.finished();
        assert!(
            !b.stalled_now(9_000_000_000),
            "finished threads are not watched"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_growing_counter_becomes_one_event_naming_it() {
        let a = [
            ("frames not taken by the recorder", 0),
            ("x", 5),
            ("snapshots superseded", 0),
        ];
        let b = [
            ("frames not taken by the recorder", 7),
            ("x", 5),
            ("snapshots superseded", 3),
        ];
        let ev = overflow_events(&a, &b, 1000);
        assert_eq!(ev.len(), 1);
        assert_eq!(ev[0].count, 7);
        assert_eq!(ev[0].tick, 1000);
        assert_eq!(ev[0].text(), "7 frames not taken by the recorder");
        assert!(overflow_events(&b, &b, 2000).is_empty());
    }
}
