//! Validation of a [`CommandRecord`] (form, elevation, times, programs and
//! the room for them) and the expansion of a program into one command per
//! shot, sent on to the executive.

use rt_core::command::{Command, CommandKind, When};
use rt_core::executive::PENDING_CAPACITY;
use rt_core::time::format_ns_as_s;

use super::state::{Intake, Origin};
use crate::wire::{
    COMMAND_RECORD_VERSION, CommandRecord, MAX_PROGRAM_SHOTS, command_flags, command_kind, reason,
    timing,
};

/// Longest inline program, first to last shot, ns (as for profile programs).
pub const MAX_PROGRAM_SPAN_NS: u64 = 600_000_000_000;
/// In-flight commands remembered for addressing their events.
const MAX_INFLIGHT: usize = 4096;

impl Intake {
    pub(super) fn check_and_send(
        &mut self,
        rec: &CommandRecord,
        now_tick: u64,
    ) -> Result<(), (u32, String)> {
        let malformed = |t: String| (reason::MALFORMED, t);
        if rec.version != COMMAND_RECORD_VERSION {
            return Err(malformed(format!(
                "command record version {} (this driver speaks {COMMAND_RECORD_VERSION})",
                rec.version
            )));
        }
        let known = if rec.kind == command_kind::SET_ISOLATION {
            command_flags::HAS_GAINS
        } else {
            command_flags::HAS_ELEVATION
        };
        if rec.flags & !known != 0 {
            return Err(malformed(format!("unknown flags {:#x}", rec.flags)));
        }
        if rec.reserved != 0 {
            return Err(malformed("reserved field is not zero".into()));
        }
        let kind = match (crate::wire::command_kind_of(rec.kind), rec.kind) {
            (Some(kind), _) => kind,
            (None, command_kind::SET_ISOLATION) if rec.sender == crate::wire::ROS_TOPIC_SENDER => {
                return Err(malformed(
                    "set-isolation over ROS 2 is the ~/set_isolation service, not ~/command".into(),
                ));
            }
            (None, command_kind::SET_ISOLATION) => {
                let refused = |t: String| (reason::MODEL_REFUSED, t);
                let setting = rec
                    .isolation()
                    .ok_or_else(|| malformed(format!("isolation mode {}", rec.shot_count)))?;
                let Some(check) = &self.cfg.isolation else {
                    return Err(refused("the model has no vibro-isolation to set".into()));
                };
                (check.0)(&setting).map_err(refused)?;
                CommandKind::SetIsolation(setting)
            }
            (None, command_kind::PAUSE | command_kind::RESUME | command_kind::STEP) => {
                return Err(malformed(format!(
                    "{} applies to `launchsim replay`, not to a live run",
                    crate::wire::command_kind_name(rec.kind)
                )));
            }
            (None, command_kind::OUTPUT) => {
                return Err(malformed(
                    "output reports come only from launchsim's own output threads, never from a client".into(),
                ));
            }
            (None, k) => return Err(malformed(format!("unknown command kind {k}"))),
        };
        // A profile program with its own laying fires at it.
        let program = (rec.kind == command_kind::PROGRAM)
            .then(|| rec.program_name().ok())
            .flatten()
            .and_then(|name| self.cfg.programs.iter().find(|p| p.name == name));
        let kind = match (kind, program) {
            (CommandKind::Fire, Some(p)) if p.laying > 0 => CommandKind::FireLaid(p.laying),
            (k, _) => k,
        };
        if rec.flags & command_flags::HAS_ELEVATION != 0 {
            let laid = program
                .and_then(|p| p.elevation_rad)
                .unwrap_or(self.cfg.elevation_rad);
            self.check_elevation(rec.elevation_rad, laid)?;
        }
        // The start tick: None = at the next tick the executive reaches.
        let start: Option<u64> = match rec.timing {
            timing::NOW => None,
            timing::AT | timing::AFTER if rec.time_ns < 0 => {
                return Err((
                    reason::BAD_TIME,
                    format!("negative time {} ns", rec.time_ns),
                ));
            }
            timing::AT => {
                let t = self.tick_of(rec.time_ns as u64);
                if t < now_tick {
                    return Err((
                        reason::IN_THE_PAST,
                        format!(
                            "{} is in the past (the run is at {})",
                            format_ns_as_s(rec.time_ns as u64),
                            format_ns_as_s(now_tick * self.cfg.dt_ns)
                        ),
                    ));
                }
                Some(t)
            }
            timing::AFTER => Some(
                now_tick
                    .saturating_add(self.cfg.lead_ticks)
                    .saturating_add(self.tick_of(rec.time_ns as u64)),
            ),
            t => return Err(malformed(format!("unknown timing {t}"))),
        };
        let ticks: Vec<u64> = if rec.kind == command_kind::PROGRAM {
            let offsets = self.program_offsets(rec)?;
            let base = start.unwrap_or(now_tick.saturating_add(self.cfg.lead_ticks));
            offsets
                .iter()
                .map(|&o| base.saturating_add(self.tick_of(o)))
                .collect()
        } else {
            // A SET_ISOLATION's shot_count is its mode.
            if rec.shot_count != 0 && rec.kind != command_kind::SET_ISOLATION {
                return Err(malformed(format!(
                    "a {} command carries no shots (shot_count {})",
                    crate::wire::command_kind_name(rec.kind),
                    rec.shot_count
                )));
            }
            match start {
                None => Vec::new(),
                Some(t) => vec![t],
            }
        };
        if let Some(&last) = ticks.iter().max()
            && last > self.cfg.last_tick
        {
            return Err((
                reason::BEYOND_END,
                format!(
                    "{} is after the run's end at {}",
                    format_ns_as_s(last.saturating_mul(self.cfg.dt_ns)),
                    format_ns_as_s(self.cfg.last_tick.saturating_mul(self.cfg.dt_ns))
                ),
            ));
        }
        let n = ticks.len().max(1);
        let scheduled = self.inflight.len() + self.own_pending;
        if scheduled + n > PENDING_CAPACITY {
            return Err((
                reason::PENDING_FULL,
                format!(
                    "{n} more command(s) would exceed the {PENDING_CAPACITY} the driver schedules at once ({scheduled} waiting)"
                ),
            ));
        }
        if self.tx.free_slots() < n {
            return Err((
                reason::QUEUE_FULL,
                format!("the command queue has no room for {n} command(s)"),
            ));
        }
        if self.inflight.len() + n > MAX_INFLIGHT {
            // Events of old commands were lost (event handoff overflow):
            // forget the oldest half rather than grow.
            let cut = self.next_id.saturating_sub(MAX_INFLIGHT as u64 / 2);
            self.inflight.retain(|&id, _| id >= cut);
        }
        let shots = n as u32;
        let whens: Vec<When> = if ticks.is_empty() {
            vec![When::Now]
        } else {
            ticks.into_iter().map(When::AtTick).collect()
        };
        for (shot, when) in whens.into_iter().enumerate() {
            let id = self.next_id;
            self.next_id += 1;
            self.inflight.insert(
                id,
                Origin {
                    sender: rec.sender,
                    request_id: rec.request_id,
                    kind: rec.kind,
                    shot: shot as u32,
                    shots,
                },
            );
            // Room was checked and this thread is the only sender after start.
            if self.tx.send(Command { kind, when, id }).is_err() {
                self.inflight.remove(&id);
                return Err((reason::QUEUE_FULL, "the command queue is full".into()));
            }
        }
        Ok(())
    }

    fn check_elevation(&self, rad: f64, laid: f64) -> Result<(), (u32, String)> {
        if !rad.is_finite() {
            return Err((reason::BAD_ANGLE, format!("elevation is {rad}")));
        }
        if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&rad) {
            return Err((
                reason::BAD_ANGLE,
                format!("elevation {:.2}° outside [0°, 90°]", rad.to_degrees()),
            ));
        }
        if (rad - laid).abs() > self.cfg.elevation_tolerance_rad {
            return Err((
                reason::BAD_ANGLE,
                format!(
                    "elevation {:.2}°: laid at {:.2}° for this command (profile programs carry their layings)",
                    rad.to_degrees(),
                    laid.to_degrees()
                ),
            ));
        }
        Ok(())
    }

    fn program_offsets(&self, rec: &CommandRecord) -> Result<Vec<u64>, (u32, String)> {
        let name = rec
            .program_name()
            .map_err(|_| (reason::MALFORMED, "program name is not UTF-8".to_string()))?;
        if !name.is_empty() {
            if rec.shot_count != 0 {
                return Err((
                    reason::MALFORMED,
                    "both a program name and inline shots".into(),
                ));
            }
            return match self.cfg.programs.iter().find(|p| p.name == name) {
                Some(p) => Ok(p.offsets_ns.clone()),
                None => {
                    let known: Vec<&str> =
                        self.cfg.programs.iter().map(|p| p.name.as_str()).collect();
                    Err((
                        reason::UNKNOWN_PROGRAM,
                        format!(
                            "unknown program '{name}' (this profile has: {})",
                            if known.is_empty() {
                                "none".to_string()
                            } else {
                                known.join(", ")
                            }
                        ),
                    ))
                }
            };
        }
        let n = rec.shot_count as usize;
        if n == 0 || n > MAX_PROGRAM_SHOTS {
            return Err((
                reason::MALFORMED,
                format!("program of {n} shots (1 to {MAX_PROGRAM_SHOTS})"),
            ));
        }
        let mut out = Vec::with_capacity(n);
        for (i, &o) in rec.shot_offsets_ns[..n].iter().enumerate() {
            if o < 0 {
                return Err((
                    reason::BAD_TIME,
                    format!("shot {i} at negative time {o} ns"),
                ));
            }
            if out.last().is_some_and(|&l| (o as u64) < l) {
                return Err((
                    reason::BAD_TIME,
                    format!("shot {i} is before shot {}", i - 1),
                ));
            }
            out.push(o as u64);
        }
        if out[n - 1] - out[0] > MAX_PROGRAM_SPAN_NS {
            return Err((
                reason::BAD_TIME,
                format!(
                    "program lasts {} (at most {})",
                    format_ns_as_s(out[n - 1] - out[0]),
                    format_ns_as_s(MAX_PROGRAM_SPAN_NS)
                ),
            ));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;
    use std::sync::atomic::AtomicU64;

    use super::super::fixtures::{intake, submit};
    use super::super::state::{IntakeConfig, NamedProgram};
    use super::*;
    use crate::wire::event_kind;
    use rt_core::command::{Event, command_queue};

    #[test]
    fn bad_records_are_rejected_with_the_reason() {
        let (mut i, rx, _) = intake(16);
        let mut cases = vec![
            (
                CommandRecord::new(command_kind::FIRE, 1, 1, timing::AT, -5),
                reason::BAD_TIME,
            ),
            (
                CommandRecord::new(command_kind::FIRE, 1, 2, timing::AT, 50_000_000),
                reason::IN_THE_PAST,
            ),
            (
                CommandRecord::new(command_kind::FIRE, 1, 3, timing::AT, 20_000_000_000),
                reason::BEYOND_END,
            ),
            (
                CommandRecord::new(99, 1, 4, timing::NOW, 0),
                reason::MALFORMED,
            ),
        ];
        let mut nan = CommandRecord::new(command_kind::FIRE, 1, 5, timing::NOW, 0);
        nan.flags = command_flags::HAS_ELEVATION;
        nan.elevation_rad = f64::NAN;
        cases.push((nan, reason::BAD_ANGLE));
        let mut other = nan;
        other.request_id = 6;
        other.elevation_rad = 45f64.to_radians();
        cases.push((other, reason::BAD_ANGLE));
        let mut unknown = CommandRecord::new(command_kind::PROGRAM, 1, 7, timing::NOW, 0);
        unknown.set_program_name("salvo-99");
        cases.push((unknown, reason::UNKNOWN_PROGRAM));
        let mut v1 = CommandRecord::new(command_kind::FIRE, 1, 8, timing::NOW, 0);
        v1.version = 2;
        cases.push((v1, reason::MALFORMED));
        for (k, (r, want)) in cases.iter().enumerate() {
            let ev = submit(&mut i, r, k as u64);
            assert_eq!(ev.len(), 1, "case {k}");
            assert_eq!(ev[0].kind, event_kind::REJECTED, "case {k}");
            assert_eq!(ev[0].reason, *want, "case {k}: {}", ev[0].text());
            assert_eq!(ev[0].request_id, r.request_id);
        }
        assert!(rx.pop().is_none());
        assert_eq!(i.stats().rejected, cases.len() as u64);
        let ev = submit(&mut i, &unknown, 100);
        assert!(ev[0].text().contains("pair"), "{}", ev[0].text());
    }

    #[test]
    fn a_named_program_becomes_one_fire_per_shot_after_the_lead() {
        let (mut i, rx, _) = intake(16);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 9, timing::NOW, 0);
        r.set_program_name("pair");
        assert!(submit(&mut i, &r, 0).is_empty());
        let lead = i.cfg.lead_ticks;
        assert_eq!(rx.pop().map(|c| c.when), Some(When::AtTick(100 + lead)));
        assert_eq!(
            rx.pop().map(|c| c.when),
            Some(When::AtTick(100 + lead + 1500))
        );
        assert!(rx.pop().is_none());
    }

    #[test]
    fn a_program_with_its_own_laying_fires_at_it_and_checks_its_elevation() {
        let (tx, rx) = command_queue(16);
        let mut cfg = IntakeConfig::new(1_000_000, 10_000, 25f64.to_radians());
        cfg.programs.push(NamedProgram {
            name: "far".into(),
            offsets_ns: vec![0, 500_000_000],
            laying: 2,
            elevation_rad: Some(45f64.to_radians()),
        });
        let mut i = Intake::new(cfg, tx, Arc::new(AtomicU64::new(0)));
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 9, timing::NOW, 0);
        r.set_program_name("far");
        r.flags |= command_flags::HAS_ELEVATION;
        // The sender believes the profile's 25°: not this program's laying.
        r.elevation_rad = 25f64.to_radians();
        let e = submit(&mut i, &r, 0);
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].reason, reason::BAD_ANGLE);
        assert!(e[0].text().contains("laid at 45.00°"), "{}", e[0].text());
        assert!(e[0].text().ends_with("layings)"), "whole: {}", e[0].text());
        r.elevation_rad = 45f64.to_radians();
        assert!(submit(&mut i, &r, 0).is_empty());
        let kinds: Vec<CommandKind> = std::iter::from_fn(|| rx.pop()).map(|c| c.kind).collect();
        assert_eq!(kinds, [CommandKind::FireLaid(2); 2]);
        // Applied, the laying goes into the event (for the run log).
        let a = i.translate(&Event::Applied(rt_core::command::StampedCommand {
            tick: 5,
            kind: CommandKind::FireLaid(2),
            id: 1,
        }));
        assert_eq!(
            (a.kind, a.command_kind, a.count),
            (event_kind::APPLIED, command_kind::PROGRAM, 2)
        );
    }

    #[test]
    fn set_isolation_is_checked_by_the_models_check_and_refused_from_the_ros_topic() {
        use rt_core::command::IsolationSetting;
        let (tx, rx) = command_queue(16);
        let mut cfg = IntakeConfig::new(1_000_000, 10_000, 0.0);
        cfg.isolation = Some(crate::intake::state::IsolationCheck(Arc::new(
            |s: &IsolationSetting| match s.gains() {
                Some(g) if g[2] > 0.5 => Err("unstable, pack full: test".to_string()),
                _ => Ok(()),
            },
        )));
        let mut i = Intake::new(cfg, tx, Arc::new(AtomicU64::new(0)));
        let ok = IsolationSetting::new(1, Some([-1.0, -0.5, -2.0, -3.0]));
        let r = CommandRecord::set_isolation(3, 9, timing::NOW, 0, ok);
        assert!(submit(&mut i, &r, 0).is_empty());
        assert_eq!(
            rx.pop().map(|c| c.kind),
            Some(CommandKind::SetIsolation(ok))
        );
        let bad = IsolationSetting::new(1, Some([-1.0, -1.0, 1.5, 1.5]));
        let e = submit(
            &mut i,
            &CommandRecord::set_isolation(3, 10, timing::NOW, 0, bad),
            0,
        );
        assert_eq!(e[0].reason, reason::MODEL_REFUSED);
        assert!(e[0].text().starts_with("unstable"), "{}", e[0].text());
        let topic =
            CommandRecord::set_isolation(crate::wire::ROS_TOPIC_SENDER, 11, timing::NOW, 0, ok);
        let e = submit(&mut i, &topic, 0);
        assert_eq!(e[0].reason, reason::MALFORMED);
        assert!(
            e[0].text().contains("~/set_isolation service"),
            "{}",
            e[0].text()
        );
        // A malformed one is refused as such before the model's check.
        let mut m = CommandRecord::set_isolation(3, 12, timing::NOW, 0, bad);
        m.reserved = 1;
        assert_eq!(submit(&mut i, &m, 0)[0].reason, reason::MALFORMED);
        assert!(rx.pop().is_none());
    }

    #[test]
    fn a_client_cannot_send_an_output_report() {
        let (tx, rx) = command_queue(16);
        let mut i = Intake::new(
            IntakeConfig::new(1_000_000, 10_000, 0.0),
            tx,
            Arc::new(AtomicU64::new(0)),
        );
        let r = CommandRecord::new(command_kind::OUTPUT, 3, 1, timing::NOW, 0);
        let e = submit(&mut i, &r, 0);
        assert_eq!(e[0].reason, reason::MALFORMED);
        assert!(
            e[0].text().contains("never from a client"),
            "{}",
            e[0].text()
        );
        assert!(rx.pop().is_none());
    }

    #[test]
    fn a_program_that_does_not_fit_the_queue_is_refused_whole() {
        let (mut i, rx, _) = intake(1);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 9, timing::NOW, 0);
        r.set_program_name("pair");
        let ev = submit(&mut i, &r, 0);
        assert_eq!(ev[0].reason, reason::QUEUE_FULL);
        assert!(rx.pop().is_none());
    }

    #[test]
    fn programs_that_would_overfill_the_schedule_are_refused_whole() {
        let (mut i, rx, _) = intake(1000);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 1, timing::AT, 5_000_000_000);
        r.shot_count = 40;
        for (k, o) in r.shot_offsets_ns.iter_mut().enumerate() {
            *o = k as i64 * 1_000_000;
        }
        assert!(submit(&mut i, &r, 0).is_empty());
        r.request_id = 2;
        let ev = submit(&mut i, &r, 1);
        assert_eq!(ev.len(), 1);
        assert_eq!(ev[0].reason, reason::PENDING_FULL, "{}", ev[0].text());
        let mut queued = 0;
        while rx.pop().is_some() {
            queued += 1;
        }
        assert_eq!(queued, 40, "only the first program");
    }

    #[test]
    fn huge_times_are_refused_without_overflow() {
        let (mut i, _rx, _) = intake(16);
        let mut r = CommandRecord::new(command_kind::PROGRAM, 3, 1, timing::AT, i64::MAX);
        r.shot_count = 2;
        r.shot_offsets_ns[1] = i64::MAX;
        let ev = submit(&mut i, &r, 0);
        assert_eq!(ev[0].reason, reason::BAD_TIME, "{}", ev[0].text());
        let far = CommandRecord::new(command_kind::FIRE, 3, 2, timing::AT, i64::MAX);
        let ev = submit(&mut i, &far, 1);
        assert_eq!(ev[0].reason, reason::BEYOND_END, "{}", ev[0].text());
        let after = CommandRecord::new(command_kind::FIRE, 3, 3, timing::AFTER, i64::MAX);
        let ev = submit(&mut i, &after, 2);
        assert_eq!(ev[0].reason, reason::BEYOND_END, "{}", ev[0].text());
    }
}
