//! Paced execution: absolute deadlines on CLOCK_MONOTONIC with
//! `clock_nanosleep(TIMER_ABSTIME)`, the overrun policy, and the loop
//! statistics.
//!
//! Tick k is released at `t0 + k·dt` and its deadline is the next release.
//! - *late*: a tick that starts after its deadline (run back to back by catch-up);
//! - *overrun*: a tick that finishes after its deadline;
//! - *dropped*: a tick that is never executed; the executive logs the range so
//!   that an offline re-simulation drops the same ticks.
//!
//! Wake-up latency is the start of a tick minus its release, for every tick
//! that starts before its deadline (it slept until its release, or started
//! late within its own slot); late catch-up ticks are counted as late instead.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::executive::{Executive, FrameSink};
use crate::frame::flags;
use crate::model::Model;
use crate::rt_setup::{self, RtConfig, RtReport};

/// What to do when ticks fall behind wall time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OverrunPolicy {
    /// Run missed ticks back to back, at most `max_late` in a row, then drop
    /// to the current slot.
    CatchUp {
        /// Late ticks allowed in a row.
        max_late: u32,
    },
    /// Drop missed ticks; sim time stays locked to wall time.
    Skip,
}

impl Default for OverrunPolicy {
    fn default() -> Self {
        Self::CatchUp { max_late: 10 }
    }
}

/// CLOCK_MONOTONIC, ns.
#[inline]
pub fn monotonic_ns() -> u64 {
    clock_ns(libc::CLOCK_MONOTONIC) as u64
}

/// CLOCK_REALTIME (the system clock), ns since the Unix epoch.
#[inline]
pub fn realtime_ns() -> i64 {
    clock_ns(libc::CLOCK_REALTIME)
}

#[inline]
fn clock_ns(id: libc::clockid_t) -> i64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: valid clock id and a valid out-pointer; vDSO, no I/O.
    unsafe { libc::clock_gettime(id, &mut ts) };
    ts.tv_sec * 1_000_000_000 + ts.tv_nsec
}

/// Sleeps until CLOCK_MONOTONIC reaches `abs_ns` (absolute, TIMER_ABSTIME),
/// resuming after signals.
#[inline]
pub fn sleep_until_ns(abs_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (abs_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (abs_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: valid timespec; remaining-time pointer unused with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            break;
        }
    }
}

/// Waits until CLOCK_MONOTONIC reaches `release` and returns the time it
/// starts at: sleeps to `release - spin_ns`, then spins on the clock (vDSO,
/// no system call) to `release`. With `spin_ns` 0 it only sleeps. A sleep
/// that overshoots the spin window returns late, as a plain sleep would.
/// `now` is the clock as the caller last read it.
#[inline]
pub fn wait_until_ns(now: u64, release: u64, spin_ns: u64) -> u64 {
    if now + spin_ns < release {
        sleep_until_ns(release - spin_ns);
    }
    let mut now = monotonic_ns();
    while now < release {
        std::hint::spin_loop();
        now = monotonic_ns();
    }
    now
}

/// Runs the executive paced until its last tick or until `stop` is set
/// (then, and at the last tick with `Executive::set_park_at_end`, it parks
/// the platform first, and does not end before it is parked, however many
/// ticks a stall drops on the way).
/// Call on the thread meant to be the loop thread: it applies `rt` first.
pub fn run_paced<M: Model, S: FrameSink>(
    exec: &mut Executive<M>,
    sink: &mut S,
    policy: OverrunPolicy,
    rt: &RtConfig,
    stop: &AtomicBool,
) -> RtReport {
    let report = rt_setup::apply(rt);
    // From here on the thread's allocations are counted, small ones served by
    // the RT pool (when `RtAllocator` is the global allocator): there should be none.
    crate::rt_alloc::enter_rt_thread();
    let period = exec.dt_ns();
    let max_late = match policy {
        OverrunPolicy::CatchUp { max_late } => max_late,
        OverrunPolicy::Skip => 0,
    };
    let t0 = monotonic_ns() + 2 * period - exec.next_tick() * period;
    let mut late_in_a_row = 0u32;
    let mut after_drop = false;
    // A stop (signal) parks the platform first: the run goes on, extended
    // by the park's bound if need be, until it is parked.
    let mut stopping = false;
    loop {
        if !stopping && stop.load(Ordering::Relaxed) {
            stopping = true;
            if !exec.begin_stop() {
                break;
            }
        }
        if stopping && exec.platform_parked() {
            break;
        }
        // The planned end parks first too when asked (outputs to a real
        // controller): the run is extended by the park's bound. `>=`: a
        // stall across the last tick drops the ticks up to the end, and the
        // end must still be reached through park.
        if !stopping && exec.park_at_end() && exec.next_tick() >= exec.last_tick() {
            stopping = exec.begin_stop();
        }
        if exec.next_tick() > exec.last_tick() {
            // Dropped ticks (a stall) carried the run past its end while the
            // platform was still on its way down: the run goes on, extended
            // from here, until it is parked.
            if !(stopping && exec.begin_stop()) {
                break;
            }
        }
        let k = exec.next_tick();
        let release = t0 + k * period;
        let deadline = release + period;
        let mut start = monotonic_ns();
        let mut pacing_flags = 0;
        if start < release {
            start = wait_until_ns(start, release, rt.spin_ns);
            late_in_a_row = 0;
        } else if start >= deadline {
            if late_in_a_row < max_late {
                late_in_a_row += 1;
                exec.stats_mut().late += 1;
                pacing_flags |= flags::LATE;
            } else {
                let slot = ((start - t0) / period).min(exec.last_tick() + 1);
                exec.drop_until(slot);
                late_in_a_row = 0;
                after_drop = true;
                continue;
            }
        } else {
            late_in_a_row = 0;
        }
        if after_drop {
            pacing_flags |= flags::AFTER_DROP;
            after_drop = false;
        }
        // A catch-up tick did not wake up: it is counted as late, not as a
        // wake-up latency (cyclictest likewise takes one sample per wake-up,
        // so one stall is one large sample in both, not one per missed tick).
        if pacing_flags & flags::LATE == 0 {
            exec.stats_mut()
                .wake_latency_ns
                .record(start.saturating_sub(release));
        }
        exec.tick(realtime_ns(), pacing_flags, sink);
        let done = monotonic_ns();
        let stats = exec.stats_mut();
        stats.compute_ns.record(done - start);
        if done > deadline {
            stats.overruns += 1;
        }
        exec.publish_live_if_due();
    }
    crate::rt_alloc::leave_rt_thread();
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wait_never_returns_before_its_release() {
        for spin_ns in [0, 50_000, 5_000_000] {
            for ahead_ns in [0, 20_000, 200_000] {
                let now = monotonic_ns();
                let release = now + ahead_ns;
                let start = wait_until_ns(now, release, spin_ns);
                assert!(start >= release, "spin {spin_ns}, ahead {ahead_ns}");
                assert!(monotonic_ns() >= start);
            }
        }
    }

    #[test]
    fn a_release_already_past_returns_at_once() {
        let release = monotonic_ns();
        std::thread::sleep(std::time::Duration::from_millis(1));
        let before = monotonic_ns();
        let start = wait_until_ns(before, release, 100_000);
        assert!(start >= before && start >= release + 1_000_000);
    }
}
