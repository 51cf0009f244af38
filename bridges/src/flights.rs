//! The flight thread: each round that leaves its tube is flown to impact
//! here, off the loop thread, so the tick's cost stays flat during a salvo.
//!
//! The loop reports an exit as an executive event ([`rt_core::Event::RoundExit`]);
//! the control thread hands it on through [`FlightPorts::exits`] (bounded,
//! lock-free; a full handoff is counted and reported as an overflow) and
//! takes the impact back from [`FlightPorts::impacts`] to publish it as a
//! `ROUND_IMPACT` event. The flight function is the profile's (a pure
//! function of the exit, so a re-simulated run gives the same impacts).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::{JoinHandle, Thread};
use std::time::Duration;

use rt_core::command::Handoff;
use rt_core::model::{RoundExit, RoundImpact};

/// A flight model: where the round of an exit lands.
pub type FlyFn = Arc<dyn Fn(&RoundExit) -> RoundImpact + Send + Sync>;

/// Rounds waiting to be flown or to be published, at most (a full BM-21
/// salvo is 40).
pub const FLIGHT_QUEUE: usize = 256;

/// The control thread's side of the flight thread.
#[derive(Clone)]
pub struct FlightPorts {
    /// Exits to fly, with the tick they left in.
    pub exits: Arc<Handoff<(u64, RoundExit)>>,
    /// Impacts flown, with their exit's tick.
    pub impacts: Arc<Handoff<(u64, RoundImpact)>>,
    /// Flights finished (flown, whether or not `impacts` took them).
    pub flown: Arc<AtomicU64>,
    alive: Arc<AtomicBool>,
    worker: Thread,
}

impl FlightPorts {
    /// Hands an exit to the flight thread; `false` (counted by the
    /// handoff) when it is full.
    pub fn send(&self, tick: u64, exit: RoundExit) -> bool {
        let ok = self.exits.push((tick, exit));
        self.worker.unpark();
        ok
    }

    /// Whether the flight thread still runs (false after it ended or
    /// panicked: nothing more will be flown).
    pub fn alive(&self) -> bool {
        self.alive.load(Ordering::Acquire)
    }
}

/// Marks the flight thread ended when dropped (also on a panic).
struct AliveGuard(Arc<AtomicBool>);

impl Drop for AliveGuard {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

/// A running flight thread.
pub struct FlightWorker {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<()>,
}

impl FlightWorker {
    /// Ends the thread after the flight under way, if any; rounds still
    /// queued are not flown (the control thread has waited for them up to
    /// its bound and reported what was left).
    pub fn finish(self) -> std::thread::Result<()> {
        self.stop.store(true, Ordering::Release);
        self.handle.thread().unpark();
        self.handle.join()
    }
}

/// Starts the flight thread with the flight model `fly`.
pub fn spawn(fly: FlyFn) -> std::io::Result<(FlightWorker, FlightPorts)> {
    let exits = Handoff::<(u64, RoundExit)>::new(FLIGHT_QUEUE);
    let impacts = Handoff::<(u64, RoundImpact)>::new(FLIGHT_QUEUE);
    let flown = Arc::new(AtomicU64::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    let alive = Arc::new(AtomicBool::new(true));
    let (ex, im, fl, st) = (exits.clone(), impacts.clone(), flown.clone(), stop.clone());
    let guard = AliveGuard(alive.clone());
    let handle = std::thread::Builder::new()
        .name("launchsim-flight".into())
        .spawn(move || {
            let _guard = guard;
            while !st.load(Ordering::Acquire) {
                match ex.pop() {
                    Some((tick, exit)) => {
                        let impact = fly(&exit);
                        // A full impact handoff is counted by it (and reported).
                        im.push((tick, impact));
                        fl.fetch_add(1, Ordering::Release);
                    }
                    None => std::thread::park_timeout(Duration::from_millis(50)),
                }
            }
        })?;
    let worker = handle.thread().clone();
    Ok((
        FlightWorker { stop, handle },
        FlightPorts {
            exits,
            impacts,
            flown,
            alive,
            worker,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exit(round: u32) -> RoundExit {
        RoundExit {
            round,
            tube: round,
            offset_ns: 0,
            laid_elevation_rad: 0.4,
            laid_traverse_rad: 0.0,
            elevation_rad: 0.4,
            traverse_rad: 0.0,
            pitch_rate_rad_s: 0.0,
            yaw_rate_rad_s: 0.0,
            tip_velocity_m_s: [0.0; 3],
            height_m: 2.0,
            muzzle_velocity_m_s: 0.0,
            peak_pressure_pa: 0.0,
            time_in_bore_s: 0.0,
        }
    }

    #[test]
    fn every_exit_is_flown_in_order() {
        let fly: FlyFn = Arc::new(|e: &RoundExit| RoundImpact {
            exit: *e,
            range_m: 1000.0 * e.round as f64,
            deviation_m: -(e.round as f64),
            time_of_flight_s: 1.0,
            apex_m: 10.0,
        });
        let (w, p) = spawn(fly).expect("spawn");
        for r in 1..=40 {
            assert!(p.send(r as u64 * 500, exit(r)));
        }
        while p.flown.load(Ordering::Acquire) < 40 {
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(p.alive());
        w.finish().expect("finish");
        assert!(!p.alive());
        for r in 1..=40u32 {
            let (tick, i) = p.impacts.pop().expect("an impact");
            assert_eq!(tick, r as u64 * 500);
            assert_eq!(i.exit.round, r);
            assert_eq!(i.range_m, 1000.0 * r as f64);
        }
        assert!(p.impacts.pop().is_none());
    }

    #[test]
    fn a_full_queue_is_counted() {
        // A flight that waits until told: the queue fills behind it.
        let gate = Arc::new(AtomicBool::new(false));
        let g = gate.clone();
        let fly: FlyFn = Arc::new(move |e: &RoundExit| {
            while !g.load(Ordering::Acquire) {
                std::thread::sleep(Duration::from_millis(1));
            }
            RoundImpact {
                exit: *e,
                range_m: 0.0,
                deviation_m: 0.0,
                time_of_flight_s: 0.0,
                apex_m: 0.0,
            }
        });
        let (w, p) = spawn(fly).expect("spawn");
        let sent = (0..FLIGHT_QUEUE as u32 + 10)
            .filter(|&r| p.send(0, exit(r)))
            .count();
        assert!(sent < FLIGHT_QUEUE + 10);
        assert_eq!(p.exits.overflows() as usize, FLIGHT_QUEUE + 10 - sent);
        // Finishing now ends the thread after the flight under way: the
        // queued rounds are not flown.
        let f = std::thread::spawn(move || w.finish());
        std::thread::sleep(Duration::from_millis(20));
        gate.store(true, Ordering::Release);
        f.join().expect("join").expect("finish");
        assert!(p.flown.load(Ordering::Acquire) <= 1);
    }

    #[test]
    fn a_panicking_flight_is_seen_as_a_dead_thread() {
        let fly: FlyFn = Arc::new(|_: &RoundExit| panic!("flight model bug"));
        let (w, p) = spawn(fly).expect("spawn");
        p.send(0, exit(1));
        while p.alive() {
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(w.finish().is_err());
        assert_eq!(p.flown.load(Ordering::Acquire), 0);
    }
}
