//! The tick allocates nothing from the system allocator: the driver's global
//! allocator counts every allocation of a thread marked real-time, over
//! thousands of MFU ticks that include launches, commands arriving through
//! the queue, rejected commands, frames and events going into their
//! handoffs, live statistics and publishing on iceoryx2. The one allocation
//! iceoryx2 makes per sent sample is served by the fixed RT pool and counted
//! exactly.

mod common;

use motion_profiles::mfu::MfuModel;
use motion_profiles::{ModelProfile, load};
use rt_core::MotionFrame;
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::executive::Executive;
use rt_core::stats::LiveStats;

// The driver's allocator: small allocations of the loop thread come from a
// fixed pool, anything else it does is counted.
#[global_allocator]
static GLOBAL: rt_core::rt_alloc::RtAllocator = rt_core::rt_alloc::RtAllocator;

use rt_core::rt_alloc::{
    enter_rt_thread, leave_rt_thread, pool_allocations, pool_blocks_in_use,
    system_allocations_on_rt_threads,
};

/// The counter is global: tests that count take turns.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn ten_thousand_mfu_ticks_with_launches_allocate_nothing() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let ModelProfile::Mfu(p) = load("mfu").expect("profile").model else {
        panic!("the bundled mfu profile is an MFU")
    };
    let model = MfuModel::new(&p, 1_000_000).expect("model");
    let frames = Handoff::<MotionFrame>::new(16_384);
    let events = Handoff::<Event>::new(1024);
    let (tx, rx) = command_queue(256);
    let mut exec = Executive::new(model, 9_999, Some(rx), events.clone())
        .with_platform(common::default_cueing())
        .expect("platform");
    let mut sink = frames.clone();
    for t in [100u64, 2_000, 2_010, 5_000] {
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::AtTick(t),
            id: t,
        })
        .expect("room");
    }
    // The platform engages, is e-stopped during a launch, parks, engages
    // again: the cueing stage and the gate run in every tick.
    for (t, kind) in [
        (0u64, CommandKind::Engage),
        (2_005, CommandKind::EStop),
        (6_000, CommandKind::Engage),
        (9_500, CommandKind::Park),
    ] {
        tx.send(Command {
            kind,
            when: When::AtTick(t),
            id: 100 + t,
        })
        .expect("room");
    }
    let (sys0, pool0) = (system_allocations_on_rt_threads(), pool_allocations());
    enter_rt_thread();
    for k in 0..10_000u64 {
        if k == 7_000 {
            // Commands arriving mid-run, one of them invalid (in the past), and a reset.
            let _ = tx.send(Command {
                kind: CommandKind::Fire,
                when: When::Now,
                id: 1,
            });
            let _ = tx.send(Command {
                kind: CommandKind::Fire,
                when: When::AtTick(3),
                id: 2,
            });
            let _ = tx.send(Command {
                kind: CommandKind::Reset,
                when: When::AtTick(9_000),
                id: 3,
            });
        }
        exec.tick(k as i64, 0, &mut sink);
    }
    leave_rt_thread();
    let system = system_allocations_on_rt_threads() - sys0;
    assert_eq!(
        system, 0,
        "the tick called the system allocator {system} times"
    );
    assert_eq!(pool_allocations() - pool0, 0, "nor the pool");
    assert_eq!(frames.len(), 10_000);
    let shots = std::iter::from_fn(|| frames.pop())
        .map(|f| f.shot_index)
        .max();
    assert_eq!(shots, Some(5));
    assert_eq!(exec.stats().rejected_commands, 1);
    let cueing = exec.cueing().expect("platform");
    assert_eq!(cueing.state(), rt_core::cueing::PlatformState::Parking);
}

#[test]
fn ticks_publishing_on_iceoryx2_and_the_handoffs_allocate_nothing() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // SAFETY: set before any iceoryx2 node exists in this process; the other
    // test of this binary reads no environment.
    unsafe {
        std::env::set_var(
            bridges::iox::PREFIX_ENV,
            format!("lstest_alloc_{}_", std::process::id()),
        )
    };
    let ModelProfile::Mfu(p) = load("mfu").expect("profile").model else {
        panic!("the bundled mfu profile is an MFU")
    };
    let model = MfuModel::new(&p, 1_000_000).expect("model");
    let node = bridges::iox::node("alloc-test").expect("node");
    let publisher = bridges::iox::MotionPublisher::create(&node, 1_000_000).expect("publisher");
    let subscriber = bridges::iox::MotionSubscriber::open(&node).expect("subscriber");
    let ros = Handoff::<MotionFrame>::new(16_384);
    let collector = Handoff::<MotionFrame>::new(16_384);
    let events = Handoff::<Event>::new(1024);
    let live = Handoff::<LiveStats>::new(16);
    let (tx, rx) = command_queue(256);
    let mut exec = Executive::new(model, 9_999, Some(rx), events.clone())
        .with_platform(common::default_cueing())
        .expect("platform");
    exec.set_live_stats(live.clone(), 1000);
    tx.send(Command {
        kind: CommandKind::Engage,
        when: When::AtTick(0),
        id: 9,
    })
    .expect("room");
    let mut sink = bridges::fanout::LoopSink {
        iox: Some(publisher),
        handoffs: vec![ros.clone(), collector.clone()],
    };
    tx.send(Command {
        kind: CommandKind::Fire,
        when: When::AtTick(500),
        id: 1,
    })
    .expect("room");
    // Warm up: the first send connects the subscriber.
    exec.tick(0, 0, &mut sink);
    exec.stats_mut().compute_ns.record(1);
    let (sys0, pool0) = (system_allocations_on_rt_threads(), pool_allocations());
    enter_rt_thread();
    for k in 1..10_000u64 {
        exec.tick(k as i64, 0, &mut sink);
        exec.stats_mut().compute_ns.record(k);
        exec.publish_live_if_due();
    }
    leave_rt_thread();
    let system = system_allocations_on_rt_threads() - sys0;
    assert_eq!(
        system, 0,
        "the tick called the system allocator {system} times"
    );
    // iceoryx2 0.10 allocates one sample state per loan (rt_core::rt_alloc):
    // exactly one pool block per frame, all returned by `send`.
    assert_eq!(pool_allocations() - pool0, 9_999);
    assert_eq!(pool_blocks_in_use(), 0);
    let failures = sink.iox.as_ref().map(|p| p.send_failures);
    assert_eq!(failures, Some(0));
    assert_eq!(exec.stats().sink_overflows, 0);
    assert_eq!(collector.len(), 10_000);
    assert_eq!(live.len(), 10);
    // The subscriber's buffer holds the newest frames, the last one tick 9999.
    let mut last = None;
    subscriber
        .drain(&mut |f: &MotionFrame| last = Some(f.tick))
        .expect("receive");
    assert_eq!(last, Some(9_999));
}

/// 5000 ticks of `model` through `cueing`, engaged at tick 0 and firing at
/// `fires` (tick each), asserting that no tick allocates: the frames and
/// the events.
fn five_seconds_allocate_nothing<M: rt_core::Model + 'static>(
    model: M,
    cueing: rt_core::cueing::Cueing,
    fires: &[u64],
) -> (
    std::sync::Arc<Handoff<MotionFrame>>,
    std::sync::Arc<Handoff<Event>>,
) {
    let frames = Handoff::<MotionFrame>::new(8192);
    let events = Handoff::<Event>::new(1024);
    let (tx, rx) = command_queue(64);
    let mut exec = Executive::new(model, 4_999, Some(rx), events.clone())
        .with_platform(cueing)
        .expect("platform");
    let mut sink = frames.clone();
    tx.send(Command {
        kind: CommandKind::Engage,
        when: When::AtTick(0),
        id: 1,
    })
    .expect("room");
    for (k, t) in fires.iter().enumerate() {
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::AtTick(*t),
            id: 10 + k as u64,
        })
        .expect("room");
    }
    let (sys0, pool0) = (system_allocations_on_rt_threads(), pool_allocations());
    enter_rt_thread();
    for k in 0..5_000u64 {
        exec.tick(k as i64, 0, &mut sink);
    }
    leave_rt_thread();
    assert_eq!(
        system_allocations_on_rt_threads() - sys0,
        0,
        "system allocator"
    );
    assert_eq!(pool_allocations() - pool0, 0, "pool");
    (frames, events)
}

#[test]
fn bm21_salvo_ticks_with_the_platform_allocate_nothing() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let motion_profiles::ModelProfile::Bm21(p) = load("bm21").expect("profile").model else {
        panic!("the bundled bm21 profile is a BM-21")
    };
    let model = motion_profiles::bm21::model::Bm21Model::new(p.params(1_000_000));
    let fires: Vec<u64> = (0..5u64).map(|k| 2_500 + 500 * k).collect();
    let (frames, _) = five_seconds_allocate_nothing(model, common::default_cueing(), &fires);
    let shots = std::iter::from_fn(|| frames.pop())
        .map(|f| f.shot_index)
        .max();
    assert_eq!(shots, Some(5));
}

#[test]
fn an_ags17_burst_with_the_platform_allocates_nothing() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let profile = load("ags17").expect("profile");
    let platform =
        motion_profiles::load_platform(profile.station_platform(), 1_000_000).expect("platform");
    let motion_profiles::ModelProfile::Ags17(p) = profile.model else {
        panic!("the bundled ags17 profile is an AGS-17")
    };
    let model = motion_profiles::ags17::model::Ags17Model::new(&p, 1_000_000).expect("model");
    let cueing = rt_core::cueing::Cueing::new(platform.config, 1_000_000).expect("cueing");
    // A burst of 10 (the trigger held for 10 rounds) at 2.5 s.
    let (frames, events) = five_seconds_allocate_nothing(model, cueing, &[2_500; 10]);
    let shots = std::iter::from_fn(|| frames.pop())
        .map(|f| f.shot_index)
        .max();
    assert_eq!(shots, Some(10));
    let exits = std::iter::from_fn(|| events.pop())
        .filter(|e| matches!(e, Event::RoundExit { .. }))
        .count();
    assert_eq!(exits, 10, "every round left the muzzle");
}

#[test]
fn a_ww4_salvo_with_the_platform_allocates_nothing_in_either_mode() {
    for mode in ["passive", "active"] {
        let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let profile = load("ww4").expect("profile");
        let platform = motion_profiles::load_platform(profile.station_platform(), 1_000_000)
            .expect("platform");
        let motion_profiles::ModelProfile::Ww4(mut p) = profile.model else {
            panic!("the bundled ww4 profile is a WW-4")
        };
        p.carrier.input = "road".into();
        p.isolation.mode = motion_profiles::ww4::profile::IsolationModeName::Passive;
        if mode == "active" {
            p.isolation.mode = motion_profiles::ww4::profile::IsolationModeName::Active;
        }
        let model = p.build(1_000_000).expect("model");
        let cueing = rt_core::cueing::Cueing::new(platform.config, 1_000_000).expect("cueing");
        // The pack's four rockets asked for at 2.5 s: the fire control
        // ignites them 0.5 s apart, each flown off the tick.
        let (frames, events) = five_seconds_allocate_nothing(model, cueing, &[2_500; 4]);
        let shots = std::iter::from_fn(|| frames.pop())
            .map(|f| f.shot_index)
            .max();
        assert_eq!(shots, Some(4), "{mode}");
        let exits = std::iter::from_fn(|| events.pop())
            .filter(|e| matches!(e, Event::RoundExit { .. }))
            .count();
        assert_eq!(exits, 4, "{mode}: every rocket left the guide");
    }
}
