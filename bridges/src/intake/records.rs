//! Event records: the `REJECTED` record of a refused command, the
//! executive's events addressed back to their commands' senders
//! ([`Intake::translate`]), and the records of rounds leaving and landing.

use rt_core::command::{Command, CommandKind, Event, FaultKind, RejectReason, When};
use rt_core::time::format_ns_as_s;

use super::state::Intake;
use crate::wire::{CommandRecord, EventRecord, command_kind, event_kind, fault, parked, reason};

pub(super) fn rejected(rec: &CommandRecord, tick: u64, code: u32, text: &str) -> EventRecord {
    let mut e = EventRecord {
        kind: event_kind::REJECTED,
        tick,
        sender: rec.sender,
        request_id: rec.request_id,
        command_kind: rec.kind,
        reason: code,
        shots: 1,
        ..EventRecord::default()
    };
    e.set_text(text);
    e
}

impl Intake {
    /// The event record of an executive event, addressed to the command's
    /// sender. Final events (applied, rejected, cancelled) forget the command.
    pub fn translate(&mut self, e: &Event) -> EventRecord {
        let mut r = EventRecord::default();
        let mut address = |r: &mut EventRecord, c: &Command, last: bool| {
            let o = if last {
                let o = self.inflight.remove(&c.id);
                if o.is_none() && c.id < self.cfg.first_id {
                    self.own_pending = self.own_pending.saturating_sub(1);
                }
                o
            } else {
                self.inflight.get(&c.id).copied()
            };
            match o {
                Some(o) => {
                    r.sender = o.sender;
                    r.request_id = o.request_id;
                    r.command_kind = o.kind;
                    r.shot = o.shot;
                    r.shots = o.shots;
                }
                None => {
                    // The driver's own commands (--fire-at): sender 0, its id.
                    r.request_id = c.id;
                    r.command_kind = crate::wire::command_kind_code(c.kind);
                    r.shots = 1;
                }
            }
        };
        let dt = self.cfg.dt_ns;
        let at = |t: u64| format_ns_as_s(t * dt);
        match *e {
            Event::Accepted { tick, command } => {
                r.kind = event_kind::ACCEPTED;
                r.tick = tick;
                address(&mut r, &command, false);
                r.set_text(&format!(
                    "{} scheduled for {} (tick {tick})",
                    command.kind,
                    at(tick)
                ));
            }
            Event::Applied(s) => {
                r.kind = event_kind::APPLIED;
                r.tick = s.tick;
                let c = Command {
                    kind: s.kind,
                    when: When::AtTick(s.tick),
                    id: s.id,
                };
                address(&mut r, &c, true);
                if let CommandKind::FireLaid(l) = s.kind {
                    // The laying of the launch, for the run log (resim).
                    r.count = l as u64;
                }
                if let CommandKind::SetIsolation(i) = s.kind {
                    // The setting, for the run log (resim): see
                    // `command_kind::SET_ISOLATION`.
                    r.count = u64::from(i.mode);
                    r.shot = u32::from(i.gains_bits.is_some());
                    if let Some(g) = i.gains() {
                        [r.elevation_rad, r.traverse_rad, r.range_m, r.deviation_m] = g;
                    }
                }
                let what = match s.kind {
                    CommandKind::Fire | CommandKind::FireLaid(_) => "launch",
                    CommandKind::Abort => "abort",
                    CommandKind::Reset => "reset",
                    CommandKind::Engage => "platform engage",
                    CommandKind::Park => "platform park",
                    CommandKind::EStop => "platform e-stop",
                    CommandKind::SetIsolation(_) => "set-isolation",
                    CommandKind::Output(_) => "output",
                };
                if let CommandKind::Output(o) = s.kind {
                    // The report, for the run log (resim): see
                    // `command_kind::OUTPUT`.
                    r.count = u64::from(o.output);
                    r.shot = crate::wire::output_event_shot(o);
                }
                match s.kind {
                    CommandKind::Output(o) => {
                        r.set_text(&format!("{o} at {} (tick {})", at(s.tick), s.tick))
                    }
                    CommandKind::SetIsolation(i) => {
                        r.set_text(&format!("{i} at {} (tick {})", at(s.tick), s.tick))
                    }
                    _ => r.set_text(&format!("{what} at {} (tick {})", at(s.tick), s.tick)),
                }
            }
            Event::Rejected {
                tick,
                command,
                reason: why,
            } => {
                r.kind = event_kind::REJECTED;
                r.tick = tick;
                r.reason = match why {
                    RejectReason::InThePast { .. } => reason::IN_THE_PAST,
                    RejectReason::BeyondEnd { .. } => reason::BEYOND_END,
                    RejectReason::PendingFull { .. } => reason::PENDING_FULL,
                    RejectReason::Model(_) => reason::MODEL_REFUSED,
                    RejectReason::Platform(_) => reason::PLATFORM_REFUSED,
                };
                address(&mut r, &command, true);
                r.set_text(&why.to_string());
            }
            Event::Cancelled { tick, command } => {
                r.kind = event_kind::CANCELLED;
                r.tick = tick;
                address(&mut r, &command, true);
                r.set_text(&format!(
                    "{} cancelled at {} by abort or reset",
                    command.kind,
                    at(tick)
                ));
            }
            Event::Fault { tick, kind } => {
                r.kind = event_kind::FAULT;
                r.tick = tick;
                r.reason = match kind {
                    FaultKind::NonFiniteOutput => fault::NON_FINITE_OUTPUT,
                    FaultKind::NonFiniteState => fault::NON_FINITE_STATE,
                };
                r.set_text(&format!("{kind:?} at {}: model reset to rest", at(tick)));
            }
            Event::Dropped { first, count } => {
                r.kind = event_kind::DROPPED;
                r.tick = first;
                r.count = count;
                r.set_text(&format!("{count} tick(s) dropped from {}", at(first)));
            }
            Event::RoundExit { tick, exit } => r = round_exit_record(tick, dt, &exit),
            Event::StopStruck { tick, strike } => {
                use rt_core::model::StopKind;
                r.kind = event_kind::STOP_STRUCK;
                r.tick = tick;
                r.offset_ns = strike.offset_ns.min(u32::MAX as u64) as u32;
                r.reason = match strike.stop {
                    StopKind::MountTravel { mount: 0 } => crate::wire::stop::MOUNT_FRONT,
                    StopKind::MountTravel { .. } => crate::wire::stop::MOUNT_REAR,
                    StopKind::BoltRear => crate::wire::stop::BOLT_REAR,
                };
                r.set_text(&format!(
                    "end stop struck at {}: {} at {:.3} m/s",
                    format_ns_as_s(tick * dt + strike.offset_ns),
                    strike.stop,
                    strike.speed_m_s
                ));
            }
            Event::Mechanism { tick, mechanism: m } => {
                use rt_core::model::MechanismKind;
                r.kind = event_kind::MECHANISM;
                r.tick = tick;
                r.offset_ns = m.offset_ns.min(u32::MAX as u64) as u32;
                r.shot = m.round;
                r.shots = 1;
                let when = format_ns_as_s(tick * dt + m.offset_ns);
                match m.kind {
                    MechanismKind::BoltClosed => {
                        r.reason = crate::wire::mechanism::BOLT_CLOSED;
                        r.time_in_bore_s = m.cycle_s;
                        r.set_text(&format!(
                            "round {}: bolt closed at {when} from {:.3} m/s, cycle {:.4} s",
                            m.round, m.speed_m_s, m.cycle_s
                        ));
                    }
                    MechanismKind::RoundFed => {
                        r.reason = crate::wire::mechanism::ROUND_FED;
                        r.set_text(&format!(
                            "round {}: next round fed at {when}, bolt at {:.3} m/s",
                            m.round, m.speed_m_s
                        ));
                    }
                }
            }
            Event::Stoppage { tick, stoppage: st } => {
                use rt_core::model::StoppageKind;
                r.kind = event_kind::STOPPAGE;
                r.tick = tick;
                r.shot = st.round;
                r.shots = 1;
                r.reason = match st.kind {
                    StoppageKind::ProjectileStuck => crate::wire::stoppage::PROJECTILE_STUCK,
                    StoppageKind::BoltStalled => crate::wire::stoppage::BOLT_STALLED,
                    StoppageKind::ShortRecoil => crate::wire::stoppage::SHORT_RECOIL,
                };
                r.set_text(&format!(
                    "stoppage, round {} at {}: {}; reset to clear",
                    st.round,
                    format_ns_as_s(tick * dt + st.offset_ns),
                    st.kind
                ));
            }
            Event::Parked { tick, report } => {
                use rt_core::cueing::StopCause;
                r.kind = event_kind::PARKED;
                r.tick = tick;
                r.count = report.ticks;
                (r.reason, r.command_kind) = match report.cause {
                    StopCause::Park => (parked::PARK, command_kind::PARK),
                    StopCause::EStop => (parked::ESTOP, command_kind::ESTOP),
                    StopCause::Watchdog => (parked::WATCHDOG, 0),
                    StopCause::PlanRefused => (parked::ENGAGE_REFUSED, 0),
                };
                r.set_text(&format!(
                    "platform parked at {}: {} took {} (bound {})",
                    at(tick),
                    report.cause.name(),
                    format_ns_as_s(report.ticks * dt),
                    format_ns_as_s(report.bound_ticks * dt)
                ));
            }
        }
        r.sim_time_ns = r.tick * dt;
        r
    }
}

fn round_fields(tick: u64, dt_ns: u64, e: &rt_core::model::RoundExit) -> EventRecord {
    EventRecord {
        tick,
        shot: e.round,
        shots: 1,
        tube: e.tube,
        // Within a tick (at most 50 ms): it fits; saturates rather than wraps.
        offset_ns: u32::try_from(e.offset_ns).unwrap_or(u32::MAX),
        elevation_rad: e.elevation_rad,
        traverse_rad: e.traverse_rad,
        muzzle_velocity_m_s: e.muzzle_velocity_m_s,
        peak_pressure_pa: e.peak_pressure_pa,
        time_in_bore_s: e.time_in_bore_s,
        sim_time_ns: tick * dt_ns,
        ..EventRecord::default()
    }
}

/// The `ROUND_EXIT` event of a round that left its tube in `tick`.
pub fn round_exit_record(tick: u64, dt_ns: u64, e: &rt_core::model::RoundExit) -> EventRecord {
    let mut r = round_fields(tick, dt_ns, e);
    r.kind = event_kind::ROUND_EXIT;
    r.set_text(&format!(
        "round {} left tube {} at {}: elevation {:.3}°, traverse {:.3}°",
        e.round,
        e.tube,
        format_ns_as_s(tick * dt_ns + e.offset_ns),
        e.elevation_rad.to_degrees(),
        e.traverse_rad.to_degrees()
    ));
    r
}

/// The `ROUND_IMPACT` event of a flown round (`tick`: its exit's).
pub fn round_impact_record(tick: u64, dt_ns: u64, i: &rt_core::model::RoundImpact) -> EventRecord {
    let mut r = round_fields(tick, dt_ns, &i.exit);
    r.kind = event_kind::ROUND_IMPACT;
    r.range_m = i.range_m;
    r.deviation_m = i.deviation_m;
    r.time_of_flight_s = i.time_of_flight_s;
    let side = if i.deviation_m < 0.0 { "left" } else { "right" };
    r.set_text(&format!(
        "round {} (tube {}): range {:.1} m, {:.1} m {side}, {:.1} s flight",
        i.exit.round,
        i.exit.tube,
        i.range_m,
        i.deviation_m.abs(),
        i.time_of_flight_s
    ));
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::EVENT_TEXT_LEN;
    use rt_core::model::{RoundExit, RoundImpact};

    fn exit() -> RoundExit {
        RoundExit {
            round: 17,
            tube: 3,
            offset_ns: 412_345,
            laid_elevation_rad: 0.7,
            laid_traverse_rad: -0.1,
            elevation_rad: 0.71,
            traverse_rad: -0.12,
            pitch_rate_rad_s: 0.3,
            yaw_rate_rad_s: -0.2,
            tip_velocity_m_s: [0.1, 0.2, 0.3],
            height_m: 1.2,
            muzzle_velocity_m_s: 185.5,
            peak_pressure_pa: 2.5e8,
            time_in_bore_s: 0.0021,
        }
    }

    fn check_round_fields(r: &EventRecord, e: &RoundExit) {
        assert_eq!((r.shot, r.shots, r.tube), (e.round, 1, e.tube));
        assert_eq!(r.offset_ns as u64, e.offset_ns);
        assert_eq!(r.elevation_rad.to_bits(), e.elevation_rad.to_bits());
        assert_eq!(r.traverse_rad.to_bits(), e.traverse_rad.to_bits());
        assert_eq!(
            r.muzzle_velocity_m_s.to_bits(),
            e.muzzle_velocity_m_s.to_bits()
        );
        assert_eq!(r.peak_pressure_pa.to_bits(), e.peak_pressure_pa.to_bits());
        assert_eq!(r.time_in_bore_s.to_bits(), e.time_in_bore_s.to_bits());
        assert_eq!(r.reserved, 0.0);
    }

    #[test]
    fn a_round_exit_carries_its_offset_and_its_in_bore_values() {
        let e = exit();
        let r = round_exit_record(1234, 1_000_000, &e);
        assert_eq!(r.kind, event_kind::ROUND_EXIT);
        assert_eq!((r.tick, r.sim_time_ns), (1234, 1_234_000_000));
        check_round_fields(&r, &e);
        assert_eq!(
            (r.range_m, r.deviation_m, r.time_of_flight_s),
            (0.0, 0.0, 0.0)
        );
        assert!(r.text().contains("at 1.234412345s"), "{}", r.text());
    }

    #[test]
    fn the_executive_s_round_exit_event_becomes_that_record() {
        let (mut i, _rx, _) = super::super::fixtures::intake(16);
        let e = exit();
        let r = i.translate(&Event::RoundExit { tick: 77, exit: e });
        assert_eq!(r, round_exit_record(77, 1_000_000, &e));
        check_round_fields(&r, &e);
    }

    #[test]
    fn a_round_impact_carries_its_exit_in_bore_values_and_its_flight() {
        let i = RoundImpact {
            exit: exit(),
            range_m: 1520.5,
            deviation_m: -3.25,
            time_of_flight_s: 9.5,
            apex_m: 120.0,
        };
        let r = round_impact_record(1234, 1_000_000, &i);
        assert_eq!(r.kind, event_kind::ROUND_IMPACT);
        check_round_fields(&r, &i.exit);
        assert_eq!(
            (r.range_m, r.deviation_m, r.time_of_flight_s),
            (1520.5, -3.25, 9.5)
        );
    }

    #[test]
    fn round_texts_fit_the_record_whole_at_their_longest() {
        // Five-digit round, a late exit in a long run, the widest angles
        // and distances: nothing is cut off.
        let mut e = exit();
        e.round = 99_999;
        e.tube = 40;
        e.offset_ns = 49_999_999;
        e.elevation_rad = -std::f64::consts::FRAC_PI_2;
        e.traverse_rad = -std::f64::consts::PI;
        let x = round_exit_record(99_999_950, 1_000_000, &e);
        let i = RoundImpact {
            exit: e,
            range_m: -123_456.7,
            deviation_m: -12_345.6,
            time_of_flight_s: 1234.5,
            apex_m: 0.0,
        };
        let y = round_impact_record(99_999_950, 1_000_000, &i);
        for r in [x, y] {
            let t = r.text();
            assert!(t.len() < EVENT_TEXT_LEN, "{} bytes: {t}", t.len());
        }
    }

    #[test]
    fn an_offset_beyond_u32_saturates() {
        let mut e = exit();
        e.offset_ns = u32::MAX as u64 + 1;
        assert_eq!(round_exit_record(1, 1, &e).offset_ns, u32::MAX);
    }
}
