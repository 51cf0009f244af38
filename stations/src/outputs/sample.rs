//! The gate's output sampled at an output's rate, at exact instants
//! `k / rate_hz` of simulation time.
//!
//! Why this keeps the gate's limits for what a controller does between
//! samples. Each gate axis (surge, sway, heave, roll, pitch, yaw) integrates
//! a jerk that is constant over a tick (`cueing::gate::axis`), so between two
//! ticks its position is the cubic fixed by the position and velocity at
//! both ends: the cubic Hermite interpolant of two consecutive frames *is*
//! the gate's trajectory, and a sample at any instant is a point of one C²
//! curve whose |velocity| and |acceleration| the gate holds within the
//! profile's limits (velocity between ticks can exceed its value at the
//! ticks by at most j·dt²/2, 1.3·10⁻⁴ m/s for the bundled heave). For
//! samples `x_k` a period T apart:
//! - `(x_k − x_{k−1}) / T` is the mean velocity over the period, so it is
//!   within the velocity limit;
//! - `(x_k − 2x_{k−1} + x_{k−2}) / T²` is the acceleration averaged with a
//!   triangular weight of unit area over two periods, so it is within the
//!   acceleration limit.
//!
//! A controller that interpolates linearly between packets moves at those
//! mean velocities, and changes them by at most that acceleration per
//! period. The same holds for the actuator lengths computed from the
//! sampled pose: they are points of the C² length trajectories whose rates
//! the loader bounds by the actuators' limits. `tests/outputs.rs` checks it
//! the other way round: the stand-in controllers compute the velocity and
//! acceleration implied by consecutive packets and compare them with the
//! platform profile's limits.
//!
//! Sampling at an instant between ticks needs the frame after it: a sample
//! leaves at most one tick after its instant.
//!
//! Time here is the loop's executed time: ticks run, `dt` each. Ticks the
//! loop dropped (a frame flagged `AFTER_DROP` follows them) did not move the
//! gate, so they are not time here: the samples stay on the gate's
//! trajectory, a period of its motion apart, and a stalled loop only delays
//! them. Frames lost before this thread took them (its handoff full: the
//! thread stalled for its whole depth) are steps the gate took unseen:
//! [`Sampler::push`] says so, and the output faults (the interpolant across
//! them is smooth but not the gate's own).

use rt_core::cueing::{Geometry, Pose};
use rt_core::frame::{MotionFrame, flags};

/// One sample of the platform's setpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Its index: the instant is `k / rate_hz` of simulation time.
    pub k: u64,
    /// Pose relative to neutral `[x, y, z, roll, pitch, yaw]` (m, rad),
    /// launchsim's base frame (x forward, y left, z up).
    pub pose: Pose,
    /// Actuator lengths at that pose, m.
    pub lengths: [f64; 6],
    /// The platform's state code and the frame flags of the tick that
    /// closes the interval (`PlatformSetpoint::state`, `flags`).
    pub state: u32,
    /// Frame flags.
    pub flags: u32,
}

#[derive(Clone, Copy, Debug)]
struct Knot {
    t: f64,
    p: Pose,
    v: Pose,
}

fn knot(f: &MotionFrame, t: f64, neutral_h: f64) -> Knot {
    let s = &f.platform;
    Knot {
        t,
        p: [
            s.position_m[0],
            s.position_m[1],
            s.position_m[2] - neutral_h,
            s.rpy_rad[0],
            s.rpy_rad[1],
            s.rpy_rad[2],
        ],
        v: [
            s.velocity_m_per_s[0],
            s.velocity_m_per_s[1],
            s.velocity_m_per_s[2],
            s.rpy_rate_rad_per_s[0],
            s.rpy_rate_rad_per_s[1],
            s.rpy_rate_rad_per_s[2],
        ],
    }
}

fn hermite(a: &Knot, b: &Knot, t: f64) -> Pose {
    let h = b.t - a.t;
    if h <= 0.0 {
        return b.p;
    }
    let s = ((t - a.t) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    std::array::from_fn(|i| h00 * a.p[i] + h10 * h * a.v[i] + h01 * b.p[i] + h11 * h * b.v[i])
}

/// See the module documentation.
#[derive(Clone, Debug)]
pub struct Sampler {
    rate_hz: f64,
    dt_s: f64,
    geometry: Geometry,
    prev: Option<Knot>,
    prev_tick: u64,
    /// Ticks the loop dropped so far (not executed: not time here).
    dropped: u64,
    next_k: u64,
}

impl Sampler {
    /// Samples at `rate_hz` a platform of `geometry` run at ticks of `dt_s`.
    pub fn new(rate_hz: f64, dt_s: f64, geometry: Geometry) -> Self {
        Self {
            rate_hz,
            dt_s,
            geometry,
            prev: None,
            prev_tick: 0,
            dropped: 0,
            next_k: 0,
        }
    }

    /// The instant of sample `k`, s of the loop's executed time.
    pub fn instant(&self, k: u64) -> f64 {
        k as f64 / self.rate_hz
    }

    /// Takes the next frame (in tick order) and hands every sample whose
    /// instant lies after the previous frame and at or before this one to
    /// `out`, in order. The first frame starts the samples at the first
    /// instant at or after it. Returns how many frames before this one were
    /// lost (ticks skipped without the loop's `AFTER_DROP`).
    pub fn push(&mut self, frame: &MotionFrame, mut out: impl FnMut(Sample)) -> u64 {
        let mut lost = 0;
        if self.prev.is_some() {
            if frame.tick <= self.prev_tick {
                return 0; // not after the last: ignore
            }
            let skipped = frame.tick - self.prev_tick - 1;
            if frame.flags & flags::AFTER_DROP != 0 {
                self.dropped += skipped;
            } else {
                lost = skipped;
            }
        }
        self.prev_tick = frame.tick;
        let t = (frame.tick - self.dropped) as f64 * self.dt_s;
        let b = knot(frame, t, self.geometry.neutral_height_m);
        let a = match self.prev {
            Some(a) => a,
            None => {
                self.next_k = (b.t * self.rate_hz - 1e-9).ceil().max(0.0) as u64;
                b
            }
        };
        while self.instant(self.next_k) <= b.t + 1e-12 {
            let t = self.instant(self.next_k);
            let pose = if t >= b.t { b.p } else { hermite(&a, &b, t) };
            out(Sample {
                k: self.next_k,
                pose,
                lengths: self.geometry.lengths(&pose),
                state: frame.platform.state,
                flags: frame.flags,
            });
            self.next_k += 1;
        }
        self.prev = Some(b);
        lost
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry() -> Geometry {
        Geometry::symmetric(0.747, 0.5623, 0.316, 0.178, 0.6607)
    }

    /// A smooth heave `z(t) = A sin(ωt)` as 1 kHz frames.
    fn frame(tick: u64) -> MotionFrame {
        let t = tick as f64 * 1e-3;
        let (a, w) = (0.05, 3.0);
        let mut f = MotionFrame {
            tick,
            sim_time_ns: tick * 1_000_000,
            ..MotionFrame::default()
        };
        f.platform.position_m[2] = 0.6607 + a * (w * t).sin();
        f.platform.velocity_m_per_s[2] = a * w * (w * t).cos();
        f
    }

    #[test]
    fn samples_fall_on_exact_instants_between_ticks() {
        let mut s = Sampler::new(60.0, 1e-3, geometry());
        let mut got = Vec::new();
        for tick in 0..1001 {
            s.push(&frame(tick), |x| got.push(x));
        }
        // 0, 1/60, …, 60/60 s: 61 samples, each the sine at its instant.
        assert_eq!(got.len(), 61);
        for x in &got {
            let t = x.k as f64 / 60.0;
            let want = 0.05 * (3.0 * t).sin();
            assert!(
                (x.pose[2] - want).abs() < 1e-9,
                "k {}: {} vs {want}",
                x.k,
                x.pose[2]
            );
        }
        let l = geometry().lengths(&got[5].pose);
        assert_eq!(got[5].lengths, l);
    }

    #[test]
    fn the_first_frame_starts_at_the_next_instant_and_repeats_are_ignored() {
        let mut s = Sampler::new(60.0, 1e-3, geometry());
        let mut got = Vec::new();
        s.push(&frame(20), |x| got.push(x.k));
        s.push(&frame(20), |x| got.push(x.k));
        assert_eq!(s.push(&frame(40), |x| got.push(x.k)), 19, "19 frames lost");
        // 20 ms: the first instant at or after it is 2/60 s = 33.3 ms.
        assert_eq!(got, [2]);
    }

    #[test]
    fn dropped_ticks_are_not_time_and_not_lost() {
        let mut s = Sampler::new(100.0, 1e-3, geometry());
        let mut got = Vec::new();
        for tick in 0..=20 {
            s.push(&frame(tick), |x| got.push(x));
        }
        // Ticks 21-49 dropped by the loop; tick 50 carries AFTER_DROP and
        // is 21 ms of executed time.
        let mut f = frame(50);
        f.flags |= rt_core::frame::flags::AFTER_DROP;
        assert_eq!(s.push(&f, |x| got.push(x)), 0);
        assert_eq!(got.iter().map(|x| x.k).collect::<Vec<_>>(), [0, 1, 2]);
        for tick in 51..=59 {
            s.push(&frame(tick), |x| got.push(x));
        }
        // 30 ms of executed time at tick 59: sample 3.
        assert_eq!(got.last().map(|x| x.k), Some(3));
    }
}
