//! How long work tells how far it has come.

/// Told how far long work has come: (done, total) in the work's own unit.
pub type Progress<'a> = &'a (dyn Fn(u64, u64) + Sync);
