//! A paced run and its offline re-simulation give the same frames bit for
//! bit (all but the wall-clock stamp and the pacing flags), with commands
//! scheduled ahead and sent live from another thread during the run.

mod common;

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use motion_profiles::mfu::MfuModel;
use motion_profiles::{ModelProfile, load};
use rt_core::MotionFrame;
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::executive::{Executive, RunLog};
use rt_core::pacing::{OverrunPolicy, run_paced};
use rt_core::rt_setup::RtConfig;

/// Every frame equal byte for byte, but for the wall stamp and pacing flags.
fn assert_same_frames(a: &[MotionFrame], b: &[MotionFrame]) {
    for (a, b) in a.iter().zip(b) {
        assert_eq!(
            a.deterministic_bytes(),
            b.deterministic_bytes(),
            "tick {}",
            a.tick
        );
    }
}

fn model() -> MfuModel {
    let ModelProfile::Mfu(p) = load("mfu").expect("profile").model else {
        panic!("the bundled mfu profile is an MFU")
    };
    MfuModel::new(&p, 1_000_000).expect("model")
}

#[test]
fn a_paced_run_and_its_offline_replay_give_identical_frames() {
    let last = 799;
    let frames = Handoff::<MotionFrame>::new(1024);
    let events = Handoff::<Event>::new(256);
    let (tx, rx) = command_queue(64);
    tx.send(Command {
        kind: CommandKind::Fire,
        when: When::AtTick(100),
        id: 1,
    })
    .expect("room");
    tx.send(Command {
        kind: CommandKind::Engage,
        when: When::AtTick(0),
        id: 4,
    })
    .expect("room");
    let mut exec = Executive::new(model(), last, Some(rx), events.clone())
        .with_platform(common::default_cueing())
        .expect("platform");
    let stop = AtomicBool::new(false);
    let mut sink = frames.clone();
    let live = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(300));
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::Now,
            id: 2,
        })
        .expect("room");
        std::thread::sleep(Duration::from_millis(100));
        tx.send(Command {
            kind: CommandKind::Abort,
            when: When::Now,
            id: 3,
        })
        .expect("room");
        tx.send(Command {
            kind: CommandKind::EStop,
            when: When::Now,
            id: 5,
        })
        .expect("room");
    });
    run_paced(
        &mut exec,
        &mut sink,
        OverrunPolicy::Skip,
        &RtConfig::none(),
        &stop,
    );
    live.join().expect("sender");
    let paced: Vec<MotionFrame> = std::iter::from_fn(|| frames.pop()).collect();
    let mut log = RunLog::default();
    for e in std::iter::from_fn(|| events.pop()) {
        log.note(&e);
    }
    assert_eq!(log.commands.len(), 5, "{log:?}");
    assert_eq!(log.commands[0].kind, CommandKind::Engage);
    // The fire scheduled at tick 100 applies there, or — when this shared
    // machine stalled the loop across it and skip dropped the ticks — at
    // the first tick run after it (seen in CI: 114).
    let at = log.commands[1].tick;
    assert!(at >= 100, "{log:?}");
    assert!(
        !paced.iter().any(|f| (100..at).contains(&f.tick)),
        "the fire at {at} skipped a tick that ran"
    );
    assert!(log.commands[2].tick > at);
    assert!(log.commands.iter().any(|c| c.kind == CommandKind::EStop));

    let mut again = Executive::new(model(), last, None, Handoff::new(256))
        .with_platform(common::default_cueing())
        .expect("platform");
    let mut offline = Vec::new();
    again.replay_log(&log, 0, &mut offline);
    assert_eq!(paced.len() as u64 + exec.stats().dropped, 800);
    assert_eq!(paced.len(), offline.len());
    assert_same_frames(&paced, &offline);
    assert_eq!(paced.iter().map(|f| f.shot_index).max(), Some(2));
}

#[test]
fn fire_at_commands_give_the_same_frames_paced_and_offline() {
    let last = 499;
    let send = |tx: &rt_core::CommandSender| {
        for (t, id) in [(50, 1), (60, 2)] {
            tx.send(Command {
                kind: CommandKind::Fire,
                when: When::AtTick(t),
                id,
            })
            .expect("room");
        }
    };
    let frames = Handoff::<MotionFrame>::new(1024);
    let (tx, rx) = command_queue(8);
    send(&tx);
    let mut exec = Executive::new(model(), last, Some(rx), Handoff::new(64));
    let mut sink = frames.clone();
    run_paced(
        &mut exec,
        &mut sink,
        OverrunPolicy::CatchUp { max_late: 1000 },
        &RtConfig::none(),
        &AtomicBool::new(false),
    );
    let paced: Vec<MotionFrame> = std::iter::from_fn(|| frames.pop()).collect();
    let (tx, rx) = command_queue(8);
    send(&tx);
    let mut off = Executive::new(model(), last, Some(rx), Handoff::new(64));
    let mut offline = Vec::new();
    off.run_offline(0, &mut offline);
    assert_eq!(
        paced.len(),
        500,
        "catch-up with a large limit drops nothing"
    );
    assert_same_frames(&paced, &offline);
}

/// Issue 18: an output's report never waits in the table of scheduled
/// commands. With the table full (64 fires scheduled far ahead), a
/// controller fault still e-stops the platform at the tick it arrives; an
/// output's first "waiting", queued before an engage at tick 0, refuses it.
#[test]
fn an_output_fault_applies_with_the_command_table_full() {
    use rt_core::cueing::{OutputCause, OutputChange, OutputHealth, PlatformState};
    use rt_core::executive::PENDING_CAPACITY;
    let frames = Handoff::<MotionFrame>::new(8192);
    let events = Handoff::<Event>::new(8192);
    let (tx, rx) = command_queue(256);
    let report = |health, cause| Command {
        kind: CommandKind::Output(OutputChange {
            output: 0,
            health,
            cause,
        }),
        when: When::Now,
        id: u64::MAX - 1,
    };
    tx.send(report(OutputHealth::Waiting, OutputCause::Connecting))
        .expect("room");
    let engage = |id, tick| Command {
        kind: CommandKind::Engage,
        when: When::AtTick(tick),
        id,
    };
    tx.send(engage(1, 0)).expect("room");
    let mut exec = Executive::new(model(), 6000, Some(rx), events.clone())
        .with_platform(common::default_cueing())
        .expect("platform");
    let mut sink = frames.clone();
    exec.tick(0, 0, &mut sink);
    tx.send(report(OutputHealth::Ready, OutputCause::Healthy))
        .expect("room");
    tx.send(engage(2, 10)).expect("room");
    for id in 0..PENDING_CAPACITY as u64 + 8 {
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::AtTick(5000),
            id: 100 + id,
        })
        .expect("room");
    }
    for k in 1..3000 {
        exec.tick(k as i64, 0, &mut sink);
        while frames.pop().is_some() {}
    }
    assert_eq!(
        exec.cueing().map(|c| c.state()),
        Some(PlatformState::Active)
    );
    tx.send(report(OutputHealth::Fault, OutputCause::Silent))
        .expect("room");
    exec.tick(3000, 0, &mut sink);
    assert_eq!(exec.cueing().map(|c| c.state()), Some(PlatformState::EStop));
    let mut full = 0;
    let mut refused_first = false;
    for e in std::iter::from_fn(|| events.pop()) {
        if let Event::Rejected {
            command, reason, ..
        } = e
        {
            if command.id == 1 {
                refused_first = reason
                    .to_string()
                    .contains("output 1's controller not ready");
            }
            if matches!(reason, rt_core::command::RejectReason::PendingFull { .. }) {
                full += 1;
            }
        }
    }
    assert!(refused_first, "the engage at tick 0 was refused: not ready");
    assert!(full >= 8, "the table was full ({full} refused)");
}
