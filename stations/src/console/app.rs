//! The console's state and keys: what the driver last said (status, frame,
//! events, impacts), the commands this console sent and what became of
//! each, and the program picker.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use bridges::status::StatusRecord;
use bridges::wire::{CommandRecord, EventRecord, command_kind, event_kind, timing};
use rt_core::MotionFrame;

use super::link::Polled;

/// Events kept for the log.
pub const EVENTS_KEPT: usize = 200;
/// Impacts kept.
pub const IMPACTS_KEPT: usize = 50;
/// Commands kept with their outcome.
pub const COMMANDS_KEPT: usize = 20;
/// A command without an answer for this long is reported unanswered.
pub const ANSWER_WITHIN: Duration = Duration::from_secs(3);

/// What a key asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// A character.
    Char(char),
    /// Space (the e-stop).
    Space,
    /// Enter.
    Enter,
    /// Escape.
    Esc,
    /// Arrow up.
    Up,
    /// Arrow down.
    Down,
}

/// A command this console sent and what became of it.
#[derive(Clone, Debug)]
pub struct Sent {
    /// Its request id.
    pub request_id: u64,
    /// What it was (`fire`, `program pair`, `e-stop`, …).
    pub label: String,
    /// When it was sent.
    pub at: Instant,
    /// Shots accepted so far (programs).
    pub accepted: u32,
    /// The outcome, once known, and whether it was a refusal.
    pub outcome: Option<(String, bool)>,
}

/// The console's state.
pub struct App {
    /// This console's sender id.
    pub sender: u64,
    next_request: u64,
    /// The driver's last status.
    pub status: Option<StatusRecord>,
    /// The last frame.
    pub frame: Option<MotionFrame>,
    /// The last events, newest last.
    pub events: VecDeque<EventRecord>,
    /// The last impacts, newest last.
    pub impacts: VecDeque<EventRecord>,
    /// The commands sent, newest last.
    pub sent: VecDeque<Sent>,
    /// The program picker, when open: the selected row.
    pub picker: Option<usize>,
    /// The last line to tell the operator (a send that failed, …).
    pub notice: String,
    /// Quit asked for.
    pub quit: bool,
}

impl App {
    /// A console with sender id `sender`.
    pub fn new(sender: u64) -> Self {
        Self {
            sender,
            next_request: 1,
            status: None,
            frame: None,
            events: VecDeque::with_capacity(EVENTS_KEPT),
            impacts: VecDeque::with_capacity(IMPACTS_KEPT),
            sent: VecDeque::with_capacity(COMMANDS_KEPT),
            picker: None,
            notice: String::new(),
            quit: false,
        }
    }

    /// The profile's programs, as the driver announced them.
    pub fn programs(&self) -> Vec<String> {
        self.status.map(|s| s.programs()).unwrap_or_default()
    }

    /// Takes what the link brought.
    pub fn absorb(&mut self, p: Polled) {
        if p.status.is_some() {
            self.status = p.status;
        }
        if p.frame.is_some() {
            self.frame = p.frame;
        }
        for e in p.events {
            if e.sender == self.sender {
                self.answer(&e);
            }
            if e.kind == event_kind::ROUND_IMPACT {
                push_bounded(&mut self.impacts, e, IMPACTS_KEPT);
            }
            push_bounded(&mut self.events, e, EVENTS_KEPT);
        }
        for s in self.sent.iter_mut().filter(|s| s.outcome.is_none()) {
            if s.at.elapsed() >= ANSWER_WITHIN {
                s.outcome = Some((
                    format!("no answer within {} s", ANSWER_WITHIN.as_secs()),
                    true,
                ));
            }
        }
    }

    fn answer(&mut self, e: &EventRecord) {
        let Some(s) = self
            .sent
            .iter_mut()
            .find(|s| s.request_id == e.request_id && s.outcome.is_none())
        else {
            return;
        };
        match e.kind {
            event_kind::REJECTED | event_kind::CANCELLED => {
                s.outcome = Some((format!("{}: {}", e.kind_name(), e.text()), true));
            }
            event_kind::ACCEPTED if e.command_kind == command_kind::PROGRAM => {
                s.accepted += 1;
                if s.accepted >= e.shots.max(1) {
                    s.outcome = Some((
                        format!("{} shots scheduled, the last {}", s.accepted, e.text()),
                        false,
                    ));
                }
            }
            event_kind::APPLIED => s.outcome = Some((format!("applied: {}", e.text()), false)),
            _ => {}
        }
    }

    /// Handles a key; gives the command to send, if it asks for one.
    pub fn key(&mut self, k: Key) -> Option<CommandRecord> {
        // The e-stop is one key, always, whatever is open.
        if k == Key::Space {
            self.picker = None;
            return Some(self.command(command_kind::ESTOP, "e-stop", None));
        }
        if let Some(row) = self.picker {
            let n = self.programs().len();
            match k {
                Key::Up => self.picker = Some(row.saturating_sub(1)),
                Key::Down => self.picker = Some((row + 1).min(n.saturating_sub(1))),
                Key::Esc | Key::Char('p') => self.picker = None,
                Key::Enter => {
                    self.picker = None;
                    let name = self.programs().get(row).cloned()?;
                    return Some(self.command(
                        command_kind::PROGRAM,
                        &format!("program {name}"),
                        Some(&name),
                    ));
                }
                Key::Char('q') => self.quit = true,
                _ => {}
            }
            return None;
        }
        let (kind, label) = match k {
            Key::Char('f') => (command_kind::FIRE, "fire"),
            Key::Char('a') => (command_kind::ABORT, "abort"),
            Key::Char('r') => (command_kind::RESET, "reset"),
            Key::Char('e') => (command_kind::ENGAGE, "engage"),
            Key::Char('k') => (command_kind::PARK, "park"),
            Key::Char('p') => {
                if self.programs().is_empty() {
                    self.notice = if self.status.is_some() {
                        "the profile has no programs".into()
                    } else {
                        "no driver: no programs to pick from".into()
                    };
                } else {
                    self.picker = Some(0);
                }
                return None;
            }
            Key::Char('q') | Key::Esc => {
                self.quit = true;
                return None;
            }
            _ => return None,
        };
        Some(self.command(kind, label, None))
    }

    fn command(&mut self, kind: u32, label: &str, program: Option<&str>) -> CommandRecord {
        let id = self.next_request;
        self.next_request += 1;
        let mut c = CommandRecord::new(kind, self.sender, id, timing::NOW, 0);
        if let Some(p) = program {
            c.set_program_name(p);
        }
        push_bounded(
            &mut self.sent,
            Sent {
                request_id: id,
                label: label.to_string(),
                at: Instant::now(),
                accepted: 0,
                outcome: None,
            },
            COMMANDS_KEPT,
        );
        c
    }

    /// A send of the newest command failed (no driver, …).
    pub fn send_failed(&mut self, why: String) {
        if let Some(s) = self.sent.back_mut() {
            s.outcome = Some((format!("not sent: {why}"), true));
        }
    }
}

fn push_bounded<T>(q: &mut VecDeque<T>, x: T, cap: usize) {
    if q.len() == cap {
        q.pop_front();
    }
    q.push_back(x);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(kind: u32, request_id: u64, sender: u64, text: &str) -> EventRecord {
        let mut e = EventRecord {
            kind,
            request_id,
            sender,
            command_kind: command_kind::FIRE,
            shots: 1,
            ..EventRecord::default()
        };
        e.set_text(text);
        e
    }

    #[test]
    fn keys_make_their_commands_and_space_stops_even_in_the_picker() {
        let mut a = App::new(7);
        assert_eq!(
            a.key(Key::Char('f')).map(|c| c.kind),
            Some(command_kind::FIRE)
        );
        assert_eq!(
            a.key(Key::Char('e')).map(|c| c.kind),
            Some(command_kind::ENGAGE)
        );
        assert_eq!(
            a.key(Key::Char('k')).map(|c| c.kind),
            Some(command_kind::PARK)
        );
        assert_eq!(a.key(Key::Char('x')), None);
        a.status = Some(StatusRecord::identity(
            "mfu",
            "mfu",
            &["pair".into(), "ripple-4".into()],
        ));
        assert_eq!(a.key(Key::Char('p')), None);
        assert_eq!(a.picker, Some(0));
        assert_eq!(a.key(Key::Down), None);
        let c = a.key(Key::Space).expect("e-stop");
        assert_eq!(c.kind, command_kind::ESTOP);
        assert_eq!(a.picker, None);
        a.key(Key::Char('p'));
        a.key(Key::Down);
        a.key(Key::Down);
        let c = a.key(Key::Enter).expect("program");
        assert_eq!(c.kind, command_kind::PROGRAM);
        assert_eq!(c.program_name(), Ok("ripple-4"));
        let ids: Vec<u64> = a.sent.iter().map(|s| s.request_id).collect();
        assert_eq!(ids, [1, 2, 3, 4, 5]);
        assert!(a.sent.iter().all(|s| s.outcome.is_none()));
    }

    #[test]
    fn answers_go_to_their_command_and_others_only_to_the_log() {
        let mut a = App::new(7);
        a.key(Key::Char('f'));
        a.key(Key::Char('e'));
        a.absorb(Polled {
            events: vec![
                event(event_kind::APPLIED, 1, 99, "someone else's"),
                event(event_kind::REJECTED, 2, 7, "platform refused: e-stop"),
                event(event_kind::APPLIED, 1, 7, "launch at tick 5"),
            ],
            ..Polled::default()
        });
        let out: Vec<_> = a.sent.iter().map(|s| s.outcome.clone()).collect();
        assert_eq!(out[0], Some(("applied: launch at tick 5".into(), false)));
        assert_eq!(
            out[1],
            Some(("rejected: platform refused: e-stop".into(), true))
        );
        assert_eq!(a.events.len(), 3);
    }
}
