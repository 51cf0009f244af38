//! Whether a run's motion settles after its last launch, and why not when
//! it does not: accumulated frame by frame off the loop (the summaries of
//! `launchsim run` and `sim`, and the profile fuzzer, which asks every
//! accepted profile to settle or to say why it does not).
//!
//! Four signals, each against its own peak since the first launch: the
//! truck body's and the launcher's acceleration and angular rate
//! magnitudes (zero at rest whatever the laying). The motion has settled
//! once all four stay below [`BAND`] of their peaks; the settling time is
//! from the end of the last launch (the last frame with a firing phase) to
//! the last frame outside the band. A run that ends with a signal still
//! outside it, or inside it for less than [`HOLD_S`], has not settled.
//! The peak is the peak so far: a frame is compared with the peak before
//! it, so a late, larger swing only makes the verdict later, never earlier.
//!
//! Why not: the linearised model's slowest-decaying mode ([`explain`]) —
//! either it takes too long for the run's time left to decay into the band (a
//! lightly damped or unstable mode: the numbers say which), or it decays
//! in time and the motion is not the linear modes' (a stop, a limit cycle,
//! a carrier that keeps moving the vehicle).

use crate::frame::MotionFrame;
use crate::modal::Mode;

/// The band the motion must fall into, as a share of each signal's peak
/// (the usual 2 % settling band).
pub const BAND: f64 = 0.02;

/// How long the motion must stay inside the band before the run's end to
/// count as settled, s.
pub const HOLD_S: f64 = 0.1;

/// The signals, in the order [`Settling`] tracks them.
pub const SIGNALS: [&str; 4] = [
    "the truck body's acceleration",
    "the truck body's angular rate",
    "the launcher's acceleration",
    "the launcher's angular rate",
];

/// The tracker.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Settling {
    dt_s: f64,
    launched: bool,
    /// The last frame with a firing phase.
    launch_end: u64,
    peak: [f64; 4],
    /// Per signal, the last frame outside the band.
    outside: [u64; 4],
    last: u64,
    now: [f64; 4],
}

/// The verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Inside the band `after_s` after the last launch ended.
    Settled {
        /// Settling time from the end of the last launch, s.
        after_s: f64,
    },
    /// Still outside the band (or not long enough inside) at the end.
    NotSettled {
        /// The signal furthest out at the end ([`SIGNALS`] index).
        signal: usize,
        /// Its value at the end over its peak.
        share: f64,
        /// From the last launch's end to the run's end, s.
        left_s: f64,
    },
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Settling {
    /// A tracker for ticks of `dt_ns`.
    pub fn new(dt_ns: u64) -> Self {
        Self {
            dt_s: dt_ns as f64 * 1e-9,
            ..Self::default()
        }
    }

    /// One frame (in tick order). No allocation.
    pub fn note(&mut self, f: &MotionFrame) {
        let v = [
            norm(f.truck.acceleration_m_per_s2),
            norm(f.truck.angular_velocity_rad_per_s),
            norm(f.launcher.acceleration_m_per_s2),
            norm(f.launcher.angular_velocity_rad_per_s),
        ];
        if f.firing_phase != 0 {
            self.launched = true;
            self.launch_end = f.tick;
        }
        if !self.launched {
            return;
        }
        for (i, vi) in v.iter().enumerate() {
            let x = if vi.is_finite() { *vi } else { f64::MAX };
            if x > BAND * self.peak[i] {
                self.outside[i] = f.tick;
            }
            self.peak[i] = self.peak[i].max(x);
        }
        self.now = v;
        self.last = f.tick;
    }

    /// The verdict, `None` if no launch was seen.
    pub fn verdict(&self) -> Option<Verdict> {
        if !self.launched {
            return None;
        }
        let out = self.outside.iter().copied().max().unwrap_or(0);
        let hold = (HOLD_S / self.dt_s).ceil() as u64;
        let left_s = self.last.saturating_sub(self.launch_end) as f64 * self.dt_s;
        if self.last >= out + hold {
            return Some(Verdict::Settled {
                after_s: (out + 1).saturating_sub(self.launch_end) as f64 * self.dt_s,
            });
        }
        let share = |i: usize| {
            if self.peak[i] > 0.0 {
                self.now[i] / self.peak[i]
            } else {
                0.0
            }
        };
        let signal = (1..4).fold(0, |b, i| if share(i) > share(b) { i } else { b });
        Some(Verdict::NotSettled {
            signal,
            share: share(signal),
            left_s,
        })
    }
}

/// How much longer than a mode's own decay into [`BAND`] the run must have
/// had before the motion's not settling is not put down to that mode. The
/// decay time counts from an amplitude equal to the signal's peak; a mode's
/// own amplitude may start larger (other modes cancelling it at the peak)
/// and the launch excites it over a while, not at once: 1.5× the decay
/// time covers a mode starting at up to 7× the peak (50^0.5). Found by the
/// profile fuzzer: an MFU with its rear axle 0.22 m behind the body's CG
/// settled 5.99 s after the launch, its slowest mode's estimate 5.94 s.
pub const DECAY_MARGIN: f64 = 1.5;

/// Why a motion did not settle ([`explain`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Why {
    /// The slowest linearised mode takes `decay_s` to decay into [`BAND`],
    /// too long for the `left_s` the run had ([`DECAY_MARGIN`]).
    SlowMode {
        /// The mode's natural frequency, Hz.
        hz: f64,
        /// Its damping ratio.
        zeta: f64,
        /// Its time to decay into the band, s.
        decay_s: f64,
        /// What the run had left after the last launch, s.
        left_s: f64,
    },
    /// A linearised mode does not decay at all.
    Undamped {
        /// Its natural frequency, Hz.
        hz: f64,
        /// Its damping ratio (≤ 0).
        zeta: f64,
    },
    /// Every linearised mode decays in time: the motion is not theirs.
    NotLinear {
        /// The slowest mode's time to decay into the band, s.
        decay_s: f64,
    },
    /// The model has no modes.
    NoModes,
}

impl std::fmt::Display for Why {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let band = BAND * 100.0;
        match *self {
            Self::SlowMode {
                hz,
                zeta,
                decay_s,
                left_s,
            } => write!(
                f,
                "its slowest linearised mode, {hz:.2} Hz at ζ {zeta:.4}, takes {decay_s:.1} s to decay to {band:.0} %: the run had {left_s:.1} s left, and {:.1} s are needed to tell",
                decay_s * DECAY_MARGIN
            ),
            Self::Undamped { hz, zeta } => write!(
                f,
                "its linearised mode {hz:.2} Hz at ζ {zeta:.4} does not decay"
            ),
            Self::NotLinear { decay_s } => write!(
                f,
                "not the linear modes' (the slowest decays to {band:.0} % in {decay_s:.1} s): a stop, a limit cycle or an input that keeps moving the vehicle"
            ),
            Self::NoModes => write!(f, "the model has no linearisation to explain it"),
        }
    }
}

/// Why a motion did not settle in `left_s`, from the linearised model's
/// modes: the slowest to decay into [`BAND`] (too slow when its decay time
/// times [`DECAY_MARGIN`] exceeds `left_s`), or, if every mode decays well
/// in time, that the motion is not the linear modes'.
pub fn explain(modes: &[Mode], left_s: f64) -> Why {
    let decay = |m: &Mode| {
        let re = m.eigenvalue.re;
        if re < 0.0 {
            (1.0 / BAND).ln() / -re
        } else {
            f64::INFINITY
        }
    };
    let Some(slowest) = modes.iter().max_by(|a, b| decay(a).total_cmp(&decay(b))) else {
        return Why::NoModes;
    };
    let (hz, zeta, t) = (
        slowest.natural_frequency_hz,
        slowest.damping_ratio,
        decay(slowest),
    );
    if !t.is_finite() {
        Why::Undamped { hz, zeta }
    } else if t * DECAY_MARGIN > left_s {
        Why::SlowMode {
            hz,
            zeta,
            decay_s: t,
            left_s,
        }
    } else {
        Why::NotLinear { decay_s: t }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::BodyKinematics;

    fn frame(tick: u64, firing: u32, a: f64) -> MotionFrame {
        let mut b = BodyKinematics::at_rest();
        b.acceleration_m_per_s2 = [0.0, 0.0, a];
        MotionFrame {
            tick,
            firing_phase: firing,
            truck: b,
            launcher: b,
            ..MotionFrame::default()
        }
    }

    #[test]
    fn a_decaying_response_settles_and_a_lasting_one_does_not() {
        let mut s = Settling::new(1_000_000);
        assert_eq!(s.verdict(), None, "no launch, no verdict");
        for k in 0..100 {
            s.note(&frame(k, 1, 10.0));
        }
        // e^(−5 t): inside 2 % after ln(50)/5 = 0.78 s.
        for k in 100..3000 {
            let t = (k - 99) as f64 * 1e-3;
            s.note(&frame(k, 0, 10.0 * (-5.0 * t).exp() * (30.0 * t).cos()));
        }
        match s.verdict() {
            Some(Verdict::Settled { after_s }) => {
                assert!((0.5..0.8).contains(&after_s), "{after_s}")
            }
            v => panic!("{v:?}"),
        }
        let mut s = Settling::new(1_000_000);
        for k in 0..3000 {
            s.note(&frame(
                k,
                u32::from(k < 100),
                10.0 * (30.0 * k as f64 * 1e-3).cos(),
            ));
        }
        match s.verdict() {
            Some(Verdict::NotSettled { signal, left_s, .. }) => {
                assert_eq!(signal, 0);
                assert!((left_s - 2.9).abs() < 1e-9, "{left_s}");
            }
            v => panic!("{v:?}"),
        }
    }

    #[test]
    fn the_reason_names_the_slowest_mode_or_says_it_is_not_the_modes() {
        let mode = |re: f64, im: f64| Mode {
            eigenvalue: nalgebra::Complex::new(re, im),
            natural_frequency_hz: (re * re + im * im).sqrt() / std::f64::consts::TAU,
            damping_ratio: -re / (re * re + im * im).sqrt(),
            oscillatory: im != 0.0,
            dominant: 0,
            dominant_share: 1.0,
        };
        let modes = [mode(-10.0, 50.0), mode(-0.1, 20.0)];
        let why = explain(&modes, 3.0).to_string();
        assert!(why.contains("takes 39.1 s to decay to 2 %"), "{why}");
        let why = explain(&modes[..1], 3.0).to_string();
        assert!(why.starts_with("not the linear modes'"), "{why}");
        // ln 50 / 2 = 1.96 s: within 3 s, but not with the margin.
        let why = explain(&[mode(-2.0, 20.0)], 2.5).to_string();
        assert!(why.contains("takes 2.0 s to decay to 2 %"), "{why}");
        let why = explain(&[mode(-2.0, 20.0)], 3.0).to_string();
        assert!(why.starts_with("not the linear modes'"), "{why}");
        assert!(matches!(
            explain(&[mode(0.5, 3.0)], 3.0),
            Why::Undamped { .. }
        ));
    }
}
