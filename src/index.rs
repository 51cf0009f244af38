//! `launchsim index FILE...`: give closed recordings their per-chunk message
//! indexes, in place (the driver runs it on each part it closes; see
//! `recordings::index` for why the recorder itself writes none).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;

/// `launchsim index`.
#[derive(Args, Clone, Debug)]
pub struct IndexArgs {
    /// The recordings (complete files; a crashed one needs `launchsim recover`).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

pub fn run(a: IndexArgs) -> Result<()> {
    // Below everything else: the driver starts this while its loop runs.
    // SAFETY: setpriority has no memory-safety preconditions.
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, 0, 10);
    }
    let mut failed = 0;
    for f in &a.files {
        match recordings::index::index_in_place(f) {
            Ok(n) => out!(
                "index: {}: {n} messages, now with message indexes",
                f.display()
            ),
            Err(e) => {
                eprintln!("launchsim: index: {e}");
                failed += 1;
            }
        }
    }
    if failed > 0 {
        bail!(
            "{failed} of {} recordings not indexed (left as they were)",
            a.files.len()
        );
    }
    Ok(())
}
