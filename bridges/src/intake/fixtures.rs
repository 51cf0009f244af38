//! The intake's test fixtures, shared by the tests of its parts.

use std::sync::Arc;
use std::sync::atomic::AtomicU64;

use rt_core::command::{Event, command_queue};

use super::state::{Intake, IntakeConfig, NamedProgram};
use crate::wire::{CommandRecord, EventRecord};

pub(super) fn intake(cap: usize) -> (Intake, rt_core::command::CommandReceiver, Arc<AtomicU64>) {
    let (tx, rx) = command_queue(cap);
    let progress = Arc::new(AtomicU64::new(100));
    let mut cfg = IntakeConfig::new(1_000_000, 10_000, 30f64.to_radians());
    cfg.programs.push(NamedProgram {
        name: "pair".into(),
        offsets_ns: vec![0, 1_500_000_000],
        laying: 0,
        elevation_rad: None,
    });
    (Intake::new(cfg, tx, progress.clone()), rx, progress)
}

pub(super) fn submit(i: &mut Intake, r: &CommandRecord, now: u64) -> Vec<EventRecord> {
    let mut v = Vec::new();
    i.submit(r, now, &mut |e| v.push(e));
    v
}

/// What the executive would report: every queued command applied.
pub(super) fn apply_all(i: &mut Intake, rx: &rt_core::command::CommandReceiver) {
    while let Some(c) = rx.pop() {
        i.translate(&Event::Applied(rt_core::command::StampedCommand {
            tick: 0,
            kind: c.kind,
            id: c.id,
        }));
    }
}
