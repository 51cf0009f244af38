//! SIGINT and SIGTERM: a flag that every runner polls, so that a run ends
//! cleanly at its next tick (the platform parks, the recording closes).

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
}

/// SIGINT and SIGTERM set [`stop_flag`] from now on.
pub fn install_stop_signal() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// Set by SIGINT/SIGTERM.
pub fn stop_flag() -> &'static AtomicBool {
    &STOP
}

/// Whether a signal asked the process to stop.
pub fn stopped() -> bool {
    STOP.load(Ordering::Relaxed)
}
