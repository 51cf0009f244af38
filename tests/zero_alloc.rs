//! The tick allocates nothing: a counting global allocator over thousands of
//! MFU ticks that include launches, commands arriving through the queue,
//! rejected commands and frames and events going into their handoffs.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use motion_profiles::mfu::MfuModel;
use motion_profiles::{ModelProfile, load};
use rt_core::MotionFrame;
use rt_core::command::{Command, CommandKind, Event, Handoff, When, command_queue};
use rt_core::executive::Executive;

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ten_thousand_mfu_ticks_with_launches_allocate_nothing() {
    let ModelProfile::Mfu(p) = load("mfu").expect("profile").model;
    let model = MfuModel::new(&p, 1_000_000).expect("model");
    let frames = Handoff::<MotionFrame>::new(16_384);
    let events = Handoff::<Event>::new(1024);
    let (tx, rx) = command_queue(256);
    let mut exec = Executive::new(model, 9_999, Some(rx), events.clone());
    let mut sink = frames.clone();
    for t in [100u64, 2_000, 2_010, 5_000] {
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::AtTick(t),
            id: t,
        })
        .expect("room");
    }
    COUNTING.store(true, Ordering::SeqCst);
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
    COUNTING.store(false, Ordering::SeqCst);
    let allocations = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(allocations, 0, "the tick allocated {allocations} times");
    assert_eq!(frames.len(), 10_000);
    let shots = std::iter::from_fn(|| frames.pop())
        .map(|f| f.shot_index)
        .max();
    assert_eq!(shots, Some(5));
    assert_eq!(exec.stats().rejected_commands, 1);
}
