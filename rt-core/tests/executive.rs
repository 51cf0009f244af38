//! Executive conformance with a small test model: command order, scheduling
//! errors, fault catching, determinism of offline re-simulation.

use std::sync::Arc;

use rt_core::MotionFrame;
use rt_core::command::{
    Command, CommandKind, Event, FaultKind, Handoff, RejectReason, When, command_queue,
};
use rt_core::executive::{Executive, RunLog};
use rt_core::frame::{BodyKinematics, flags};
use rt_core::model::{LinearisedModel, Model, ModelOutput, ModelRefusal, RoundExit};

/// A model whose launcher pitch ramps while fired; it can be told to emit NaN.
#[derive(Default)]
struct Ramp {
    state: RampState,
    nan_at_step: Option<u64>,
    /// Steps at which a round leaves (with a non-finite height if `true`).
    exits: Vec<(u64, bool)>,
    pending_exit: Option<RoundExit>,
}

#[derive(Clone, Copy, Default)]
struct RampState {
    steps: u64,
    angle: f64,
    rate: f64,
    shots: u32,
}

impl Model for Ramp {
    type State = RampState;
    fn name(&self) -> &'static str {
        "ramp"
    }
    fn dt_ns(&self) -> u64 {
        1_000_000
    }
    fn step(&mut self, out: &mut ModelOutput) {
        let s = &mut self.state;
        out.launcher = BodyKinematics::from_heave_pitch([0.0; 3], [s.angle, s.rate, 0.0]);
        if Some(s.steps) == self.nan_at_step {
            out.launcher.position_m[2] = f64::NAN;
            self.nan_at_step = None;
        }
        if let Some(i) = self.exits.iter().position(|(k, _)| *k == s.steps) {
            let (_, bad) = self.exits.remove(i);
            self.pending_exit = Some(RoundExit {
                round: 1,
                tube: 1,
                offset_ns: 1_000_000,
                laid_elevation_rad: 0.4,
                laid_traverse_rad: 0.0,
                elevation_rad: 0.4,
                traverse_rad: 0.0,
                pitch_rate_rad_s: 0.0,
                yaw_rate_rad_s: 0.0,
                tip_velocity_m_s: [0.0; 3],
                height_m: if bad { f64::NAN } else { 2.0 },
                muzzle_velocity_m_s: 0.0,
                peak_pressure_pa: 0.0,
                time_in_bore_s: 0.0,
            });
        }
        out.shot_index = s.shots;
        out.firing_phase = u32::from(s.rate != 0.0);
        s.angle += s.rate * 1e-3;
        s.steps += 1;
    }
    fn fire(&mut self) -> Result<(), ModelRefusal> {
        if self.state.shots == 3 {
            return Err(ModelRefusal::NoRoundsLeft);
        }
        self.state.shots += 1;
        self.state.rate += 1.0;
        Ok(())
    }
    fn abort(&mut self) {
        self.state.rate = 0.0;
    }
    fn reset(&mut self) {
        self.state = RampState::default();
        self.pending_exit = None;
    }
    fn take_round_exit(&mut self) -> Option<RoundExit> {
        self.pending_exit.take()
    }
    fn state(&self) -> RampState {
        self.state
    }
    fn restore(&mut self, s: &RampState) {
        self.state = *s;
    }
    fn state_is_finite(&self) -> bool {
        self.state.angle.is_finite()
    }
    fn linearised(&self) -> LinearisedModel {
        LinearisedModel {
            coordinates: vec!["angle [rad]".into()],
            mass: nalgebra::DMatrix::identity(1, 1),
            damping: nalgebra::DMatrix::zeros(1, 1),
            stiffness: nalgebra::DMatrix::identity(1, 1),
        }
    }
}

fn fire_at(t: u64, id: u64) -> Command {
    Command {
        kind: CommandKind::Fire,
        when: When::AtTick(t),
        id,
    }
}

fn drain(events: &Handoff<Event>) -> Vec<Event> {
    std::iter::from_fn(|| events.pop()).collect()
}

#[test]
fn commands_due_at_the_same_tick_apply_in_a_defined_order_whatever_thread_sent_them() {
    let mut logs = Vec::new();
    for reverse in [false, true] {
        let (tx, rx) = command_queue(64);
        let events = Handoff::new(64);
        let cmds = [
            fire_at(5, 1),
            Command {
                kind: CommandKind::Reset,
                when: When::AtTick(5),
                id: 2,
            },
            fire_at(5, 3),
        ];
        // Each command from its own thread, in one order or the other.
        let order: Vec<Command> = if reverse {
            cmds.iter().rev().copied().collect()
        } else {
            cmds.to_vec()
        };
        for c in order {
            let tx = tx.clone();
            std::thread::spawn(move || tx.send(c).expect("queue has room"))
                .join()
                .expect("sender");
        }
        let mut exec = Executive::new(Ramp::default(), 9, Some(rx), events.clone());
        exec.run_offline(0, &mut Vec::new());
        let mut log = RunLog::default();
        for e in drain(&events) {
            log.note(&e);
        }
        logs.push(log);
    }
    assert_eq!(logs[0], logs[1]);
    let kinds: Vec<_> = logs[0]
        .commands
        .iter()
        .map(|c| (c.tick, c.kind, c.id))
        .collect();
    // Reset first (so the fires of the same tick act on the rested model), then fires by id.
    assert_eq!(
        kinds,
        vec![
            (5, CommandKind::Reset, 2),
            (5, CommandKind::Fire, 1),
            (5, CommandKind::Fire, 3)
        ]
    );
}

#[test]
fn an_abort_cancels_a_fire_due_at_the_same_tick_and_later_ones() {
    let (tx, rx) = command_queue(8);
    let events = Handoff::new(64);
    tx.send(fire_at(3, 1)).expect("room");
    tx.send(fire_at(7, 2)).expect("room");
    tx.send(Command {
        kind: CommandKind::Abort,
        when: When::AtTick(3),
        id: 3,
    })
    .expect("room");
    let mut exec = Executive::new(Ramp::default(), 9, Some(rx), events.clone());
    let mut frames = Vec::new();
    exec.run_offline(0, &mut frames);
    let ev = drain(&events);
    assert_eq!(
        ev.iter()
            .filter(|e| matches!(e, Event::Cancelled { .. }))
            .count(),
        2
    );
    assert!(frames.iter().all(|f| f.shot_index == 0));
}

#[test]
fn past_and_beyond_end_commands_are_rejected_with_their_reason() {
    let (tx, rx) = command_queue(8);
    let events = Handoff::new(64);
    let mut exec = Executive::new(Ramp::default(), 9, Some(rx), events.clone());
    let mut frames = Vec::new();
    for _ in 0..5 {
        exec.tick(0, 0, &mut frames);
    }
    tx.send(fire_at(2, 1)).expect("room");
    tx.send(fire_at(10, 2)).expect("room");
    exec.tick(0, 0, &mut frames);
    let ev = drain(&events);
    assert!(ev.contains(&Event::Rejected {
        tick: 5,
        command: fire_at(2, 1),
        reason: RejectReason::InThePast {
            requested: 2,
            now: 5
        }
    }));
    assert!(ev.contains(&Event::Rejected {
        tick: 5,
        command: fire_at(10, 2),
        reason: RejectReason::BeyondEnd {
            requested: 10,
            last: 9
        }
    }));
    assert_eq!(exec.stats().rejected_commands, 2);
}

#[test]
fn a_model_refusal_becomes_a_rejection_event() {
    let events = Handoff::new(64);
    let mut exec = Executive::new(Ramp::default(), 9, None, events.clone());
    for i in 0..4 {
        exec.schedule(fire_at(1, i));
    }
    exec.run_offline(0, &mut Vec::new());
    let ev = drain(&events);
    assert!(ev.iter().any(|e| matches!(
        e,
        Event::Rejected {
            reason: RejectReason::Model(ModelRefusal::NoRoundsLeft),
            ..
        }
    )));
}

#[test]
fn a_non_finite_output_is_caught_reported_and_the_model_reset() {
    let events = Handoff::new(64);
    let model = Ramp {
        nan_at_step: Some(4),
        ..Ramp::default()
    };
    let mut exec = Executive::new(model, 9, None, events.clone());
    exec.schedule(fire_at(1, 1));
    let mut frames: Vec<MotionFrame> = Vec::new();
    exec.run_offline(0, &mut frames);
    assert!(
        frames
            .iter()
            .all(|f| f.truck.is_finite() && f.launcher.is_finite())
    );
    assert_ne!(frames[4].flags & flags::FAULT, 0);
    assert_eq!(frames[4].launcher, BodyKinematics::at_rest());
    assert_eq!(
        frames[5].launcher.angular_velocity_rad_per_s[1], 0.0,
        "reset to rest"
    );
    assert!(drain(&events).contains(&Event::Fault {
        tick: 4,
        kind: FaultKind::NonFiniteOutput
    }));
    assert_eq!(exec.stats().faults, 1);
}

#[test]
fn replaying_a_run_log_with_drops_gives_the_same_frames_bit_for_bit() {
    let (tx, rx) = command_queue(8);
    let events = Handoff::new(64);
    tx.send(fire_at(2, 1)).expect("room");
    tx.send(fire_at(6, 2)).expect("room");
    let mut exec = Executive::new(Ramp::default(), 19, Some(rx), events.clone());
    let mut original = Vec::new();
    for _ in 0..4 {
        exec.tick(123, 0, &mut original);
    }
    exec.drop_until(8); // ticks 4..=7 dropped, the fire due at 6 lands at 8
    while exec.next_tick() <= 19 {
        exec.tick(456, flags::AFTER_DROP, &mut original);
    }
    let mut log = RunLog::default();
    for e in drain(&events) {
        log.note(&e);
    }
    assert_eq!(log.drops, vec![(4, 4)]);
    assert_eq!(log.commands.len(), 2);
    assert_eq!(log.commands[1].tick, 8);
    let replay_events: Arc<Handoff<Event>> = Handoff::new(64);
    let mut again = Executive::new(Ramp::default(), 19, None, replay_events);
    let mut replayed = Vec::new();
    again.replay_log(&log, 0, &mut replayed);
    assert_eq!(original.len(), replayed.len());
    for (a, b) in original.iter().zip(&replayed) {
        assert_eq!(
            a.deterministic_bytes(),
            b.deterministic_bytes(),
            "tick {}",
            a.tick
        );
    }
}

#[test]
fn a_round_leaving_in_a_faulting_step_is_still_reported_unless_it_is_not_finite() {
    let events = Handoff::new(64);
    let model = Ramp {
        nan_at_step: Some(3),
        exits: vec![(3, false)],
        ..Ramp::default()
    };
    let mut exec = Executive::new(model, 9, None, events.clone());
    let mut frames: Vec<MotionFrame> = Vec::new();
    exec.run_offline(0, &mut frames);
    let seen: Vec<String> = drain(&events)
        .iter()
        .map(|e| match e {
            Event::RoundExit { tick, exit } => format!("exit {tick} {}", exit.round),
            Event::Fault { tick, .. } => format!("fault {tick}"),
            other => format!("{other:?}"),
        })
        .collect();
    // The exit of step 3 comes before that step's fault (and its reset).
    assert_eq!(seen, ["exit 3 1", "fault 3"]);
    let events = Handoff::new(64);
    let model = Ramp {
        exits: vec![(1, true), (2, false)],
        ..Ramp::default()
    };
    let mut exec = Executive::new(model, 4, None, events.clone());
    exec.run_offline(0, &mut frames);
    let exits: Vec<u64> = drain(&events)
        .iter()
        .filter_map(|e| match e {
            Event::RoundExit { tick, .. } => Some(*tick),
            _ => None,
        })
        .collect();
    assert_eq!(exits, [2], "the non-finite exit of tick 1 is left out");
}
