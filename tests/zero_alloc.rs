//! The tick allocates nothing from the system allocator: the driver's global
//! allocator counts every allocation of a thread marked real-time, over
//! thousands of MFU ticks that include launches, commands arriving through
//! the queue, rejected commands, frames and events going into their
//! handoffs, live statistics and publishing on iceoryx2 — with iceoryx2
//! clients (a node, a subscriber and a listener each) joining and leaving
//! throughout the measured window, for every bundled model. iceoryx2 connects
//! a new client inside its publisher's `send`, with heap and system calls;
//! that runs on the motion thread (`bridges::motion_thread`), and these tests
//! show that none of it reaches the loop thread. Neither the system
//! allocator nor the RT pool is called.

mod common;

use motion_profiles::mfu::MfuModel;
use motion_profiles::{ModelProfile, load};
use rt_core::MotionFrame;
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::executive::Executive;
use rt_core::stats::LiveStats;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

// The driver's allocator: small allocations of the loop thread come from a
// fixed pool, anything else it does is counted.
#[global_allocator]
static GLOBAL: rt_core::rt_alloc::RtAllocator = rt_core::rt_alloc::RtAllocator;

use rt_core::rt_alloc::{
    enter_rt_thread, leave_rt_thread, pool_allocations, system_allocations_on_rt_threads,
};

/// The counter is global: tests that count take turns.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());
static PREFIX: std::sync::Once = std::sync::Once::new();

/// This process's own iceoryx2 domain (call holding `SERIAL`).
fn own_iceoryx2_domain() {
    // SAFETY: set once, while every other test of this binary waits for
    // `SERIAL`, before any iceoryx2 node exists.
    PREFIX.call_once(|| unsafe {
        std::env::set_var(
            bridges::iox::PREFIX_ENV,
            format!("lstest_alloc_{}_", std::process::id()),
        )
    });
}

/// iceoryx2 clients coming and going on another thread: each makes a node,
/// opens the motion service (a subscriber and a listener), reads for a
/// while and leaves.
struct Churn {
    stop: Arc<AtomicBool>,
    handle: std::thread::JoinHandle<(u32, u64)>,
}

fn churn() -> Churn {
    let stop = Arc::new(AtomicBool::new(false));
    let stop_in = stop.clone();
    let handle = std::thread::spawn(move || {
        let (mut joins, mut frames) = (0u32, 0u64);
        while !stop_in.load(Ordering::Acquire) {
            let node = bridges::iox::node(&format!("churn-{joins}")).expect("client node");
            let sub = bridges::iox::MotionSubscriber::open(&node).expect("client subscriber");
            joins += 1;
            for _ in 0..3 {
                frames += sub
                    .wait_and_drain(Duration::from_millis(10), |_| {})
                    .expect("client receive") as u64;
            }
            drop(sub);
            drop(node);
            std::thread::sleep(Duration::from_millis(5));
        }
        (joins, frames)
    });
    Churn { stop, handle }
}

impl Churn {
    /// Stops the clients; returns how many joined and the frames they read.
    fn finish(self) -> (u32, u64) {
        self.stop.store(true, Ordering::Release);
        self.handle.join().expect("client thread")
    }
}

/// Paces the measured ticks loosely (a sleep between ticks, as the paced
/// loop sleeps) so that clients have time to come and go.
const TICK_GAP: Duration = Duration::from_micros(200);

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
    own_iceoryx2_domain();
    let ModelProfile::Mfu(p) = load("mfu").expect("profile").model else {
        panic!("the bundled mfu profile is an MFU")
    };
    let model = MfuModel::new(&p, 1_000_000).expect("model");
    let (motion, outlet) =
        bridges::motion_thread::spawn(1_000_000, &rt_core::rt_setup::RtConfig::none())
            .expect("motion thread");
    let node = bridges::iox::node("alloc-test").expect("node");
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
        iox: Some(outlet),
        handoffs: vec![ros.clone(), collector.clone()],
    };
    tx.send(Command {
        kind: CommandKind::Fire,
        when: When::AtTick(500),
        id: 1,
    })
    .expect("room");
    let clients = churn();
    let (sys0, pool0) = (system_allocations_on_rt_threads(), pool_allocations());
    enter_rt_thread();
    for k in 0..10_000u64 {
        exec.tick(k as i64, 0, &mut sink);
        exec.stats_mut().compute_ns.record(k);
        exec.publish_live_if_due();
        std::thread::sleep(TICK_GAP);
    }
    leave_rt_thread();
    let system = system_allocations_on_rt_threads() - sys0;
    let pool = pool_allocations() - pool0;
    let (joins, read) = clients.finish();
    let overflows = sink.iox.as_ref().map(|o| o.handoff().overflows());
    drop(sink);
    let report = motion.finish().expect("motion thread");
    assert_eq!(
        system, 0,
        "the tick called the system allocator {system} times"
    );
    assert_eq!(pool, 0, "nor the pool");
    assert!(joins >= 10, "clients joined and left {joins} times");
    assert!(read > 0, "the clients read frames");
    assert_eq!(overflows, Some(0));
    assert_eq!(report.sent, 10_000);
    assert_eq!(report.send_failures, 0);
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
/// `fires` (tick each), publishing on iceoryx2 while clients join and leave,
/// asserting that no tick allocates: the frames and the events.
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
    own_iceoryx2_domain();
    let (motion, outlet) =
        bridges::motion_thread::spawn(1_000_000, &rt_core::rt_setup::RtConfig::none())
            .expect("motion thread");
    let mut sink = bridges::fanout::LoopSink {
        iox: Some(outlet),
        handoffs: vec![frames.clone()],
    };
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
    let clients = churn();
    let (sys0, pool0) = (system_allocations_on_rt_threads(), pool_allocations());
    enter_rt_thread();
    for k in 0..5_000u64 {
        exec.tick(k as i64, 0, &mut sink);
        std::thread::sleep(TICK_GAP);
    }
    leave_rt_thread();
    let (system, pool) = (
        system_allocations_on_rt_threads() - sys0,
        pool_allocations() - pool0,
    );
    let (joins, read) = clients.finish();
    drop(sink);
    let report = motion.finish().expect("motion thread");
    assert_eq!(system, 0, "system allocator");
    assert_eq!(pool, 0, "pool");
    assert!(joins >= 5, "clients joined and left {joins} times");
    assert!(read > 0, "the clients read frames");
    assert_eq!(report.sent, 5_000, "every frame sent on iceoryx2");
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
