//! Whether the mounts' loop settles with given gains once its limits act:
//! the servos' rate and stroke limits and the mounts' end stops, which the
//! linearisation of [`super::stability`] cannot see (issue 29: `k_s2 = −3`
//! passes the eigenvalue check, yet with the servo's 0.5 m/s rate limit a
//! launch leaves the platform swinging ±51 mm for good).
//!
//! # Why a bounded simulation, and what it proves
//! A describing function of a rate-limited lag in a two-servo, three-body
//! loop has no closed form and a circle criterion for it would refuse most
//! useful gains; instead the same system the model steps is run, off the
//! tick, from the hostile starts that reach any limit cycle the loop has:
//! the worst launch the profile can fire (the whole pack at the fire
//! control's interval), and the platform released at rest with its mounts
//! near their stops in heave and in pitch, and (a lagging servo) with both
//! servos at an end of their stroke. A run *settles* once, after its
//! excitation has ended, a whole window passes in the linear regime — no
//! servo within 5 % of its rate limit or 1 % of its stroke's end, no mount
//! on its stop — and the motion shrank over it: from then on the loop is
//! the linear one, whose decay the eigenvalue check has proven. A run that
//! does not settle within [`SETTLE_S`] is a lasting oscillation (or a
//! decay too slow to be an isolation) and the gains are refused, naming
//! the start, the amplitude, its frequency and the limit that held it.
//!
//! Cost: a settling run stops early (the bundled gains: under a second of
//! simulated time per start, ~5 ms); a refused one runs [`SETTLE_S`] per
//! start, at most ~0.15 s of CPU for all of them. Results are memoised by
//! the caller ([`super::stability::check_setting`]'s users).

use super::isolation::{Gains, IsolationMode};
use super::launcher::{A, Y};
use super::system::{SysState, System};

/// How long after its excitation a start may take to settle, s (assumed:
/// an isolation that rings for longer is no isolation; the linear check
/// already asks every mode to decay at 0.1/s or faster).
pub const SETTLE_S: f64 = 8.0;

/// The window over which the regime is judged, s (about four periods of
/// the mounts' slowest mode, near 8 Hz, and two of the guide's).
const WINDOW_S: f64 = 0.5;

/// The sub-step of the check's runs, s (the bundled profile's own).
const STEP_S: f64 = 1e-3;

/// A start of the check.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Start {
    /// The whole pack fired at the fire control's interval, from rest.
    Salvo,
    /// The platform raised so that its mounts are near their stops.
    HeaveAtStop,
    /// The platform pitched so that its farther mount is near its stop.
    PitchAtStop,
    /// Both servos at the end of their stroke (a lagging servo).
    ServosAtStroke,
}

impl Start {
    fn name(self) -> &'static str {
        match self {
            Self::Salvo => "a full salvo",
            Self::HeaveAtStop => "heave at the stops",
            Self::PitchAtStop => "pitch at the stops",
            Self::ServosAtStroke => "servos at full stroke",
        }
    }
}

/// Which limit held a window out of the linear regime.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Limits {
    rate: bool,
    stroke: bool,
    stop: bool,
}

impl Limits {
    fn any(self) -> bool {
        self.rate || self.stroke || self.stop
    }

    fn name(self) -> &'static str {
        if self.rate {
            "servo rate-limited"
        } else if self.stroke {
            "servo at full stroke"
        } else if self.stop {
            "mounts on their stops"
        } else {
            "decaying too slowly"
        }
    }
}

/// `Ok` if the loop with `gains` settles from every start (module doc);
/// else the verdict, short enough for an event's text with the gains.
pub fn check(sys: &System, gains: [Gains; 2], salvo_interval_s: f64) -> Result<(), String> {
    let lagging = sys.params().servo.time_constant_s > 0.0;
    for start in [
        Start::Salvo,
        Start::HeaveAtStop,
        Start::PitchAtStop,
        Start::ServosAtStroke,
    ] {
        if start == Start::ServosAtStroke && !lagging {
            // The ideal servo's stroke is the control law's: no state.
            continue;
        }
        run(sys, gains, salvo_interval_s, start)?;
    }
    Ok(())
}

/// The start's state: at rest but for what the start displaces.
fn initial(sys: &System, gains: [Gains; 2], start: Start) -> SysState {
    let p = sys.params();
    let travel = p.launcher.stops.travel_m;
    // 95 % of the travel, or of the servo's stroke when the mounts have no
    // stops (the launcher's own tests).
    let reach = 0.95
        * if travel.is_finite() {
            travel
        } else {
            p.servo.stroke_m
        };
    let mut s = sys.at_rest();
    s.mode = IsolationMode::Active;
    s.gains = gains;
    match start {
        Start::Salvo => {}
        Start::HeaveAtStop => s.q[Y] = reach,
        Start::PitchAtStop => {
            let x = p.launcher.mounts[0]
                .x_m
                .abs()
                .max(p.launcher.mounts[1].x_m.abs());
            s.q[A] = (reach / x).clamp(-1.0, 1.0).asin();
        }
        Start::ServosAtStroke => s.u = [p.servo.stroke_m; 2],
    }
    s
}

fn run(sys: &System, gains: [Gains; 2], salvo_interval_s: f64, start: Start) -> Result<(), String> {
    let p = sys.params();
    let mut s = initial(sys, gains, start);
    let salvo = start == Start::Salvo;
    let mut last_ignition = f64::NEG_INFINITY;
    let per_window = (WINDOW_S / STEP_S).round() as usize;
    // Generous: every rocket's burn and time on the guide, then SETTLE_S.
    let excitation_s = if salvo {
        p.tubes as f64 * (salvo_interval_s + p.rocket.burn_time_s) + p.rocket.burn_time_s
    } else {
        0.0
    };
    let windows = ((excitation_s + SETTLE_S) / WINDOW_S).ceil() as usize;
    let travel = p.launcher.stops.travel_m;
    let (rate, stroke) = (p.servo.rate_m_s, p.servo.stroke_m);
    let lagging = p.servo.time_constant_s > 0.0;
    let amplitude = |s: &SysState| {
        p.launcher
            .mounts
            .iter()
            .map(|m| (s.q[Y] + m.x_m * s.q[A].sin()).abs())
            .fold(0.0, f64::max)
    };
    let mut excited_until = 0.0f64;
    let mut last = (0.0, 0.0, 0.0, Limits::default());
    for _ in 0..windows {
        let before = amplitude(&s);
        let (mut peak, mut crossings, mut sign) = (0.0f64, 0u32, s.q[Y].signum());
        let mut limits = Limits::default();
        let mut excited = false;
        for _ in 0..per_window {
            if salvo
                && s.active.is_none()
                && s.loaded != 0
                && s.t - last_ignition >= salvo_interval_s - 1e-12
                && sys.ignite(&mut s)
            {
                last_ignition = s.t;
            }
            // A rocket on the guide, or a motor still burning (a rocket
            // that never leaves is stuck once burnt out: no longer a force).
            excited |=
                s.active.is_some_and(|a| !a.stuck) || s.t < last_ignition + p.rocket.burn_time_s;
            let mut left = STEP_S;
            for _ in 0..8 {
                if left <= 1e-12 {
                    break;
                }
                let (_, _, used, strikes) = sys.step(&mut s, left);
                left -= used;
                limits.stop |= strikes.iter().any(|v| *v > 0.0);
            }
            let (_, strokes) = sys.base(&s);
            for (u, ud) in strokes {
                limits.rate |= lagging && ud.abs() >= 0.95 * rate;
                limits.stroke |= u.abs() >= 0.99 * stroke;
            }
            limits.stop |= sys.deflections(&s).iter().any(|(d, _)| d.abs() > travel);
            peak = peak.max(amplitude(&s));
            let now = s.q[Y].signum();
            if now != sign && now != 0.0 {
                crossings += 1;
                sign = now;
            }
            if !s.q.iter().chain(s.qd.iter()).all(|v| v.is_finite()) {
                return Err(format!(
                    "diverges from {} ({} s): not finite",
                    start.name(),
                    fmt(s.t)
                ));
            }
        }
        if excited {
            excited_until = s.t;
        }
        let after = amplitude(&s);
        if s.t > excited_until + 1e-9 && !limits.any() && after <= before.max(1e-9) {
            return Ok(());
        }
        last = (peak, f64::from(crossings) / (2.0 * WINDOW_S), s.t, limits);
    }
    let (peak, hz, t, limits) = last;
    Err(format!(
        "cycles: from {}, ±{:.0} mm at {:.1} Hz after {} s ({})",
        start.name(),
        peak * 1e3,
        hz,
        fmt(t),
        limits.name()
    ))
}

fn fmt(t: f64) -> String {
    let s = format!("{t:.1}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::ww4::launcher::ThrustReaction;
    use crate::ww4::system::tests::params;

    pub(crate) fn lagging(k2: f64) -> (System, [Gains; 2]) {
        let mut p = params(ThrustReaction::Guide, IsolationMode::Active);
        p.servo.time_constant_s = 0.002;
        p.servo.rate_m_s = 0.5;
        let g = [Gains {
            carrier: -1.0,
            platform: k2,
        }; 2];
        (System::new(p).expect("stands"), g)
    }

    #[test]
    fn the_bundled_gain_settles_and_stronger_ones_cycle_on_the_servo_s_rate_limit() {
        let (sys, g) = lagging(-0.5);
        assert_eq!(check(&sys, g, 0.5), Ok(()));
        // −2 (the bundled gain before issue 29) cycles once a disturbance
        // saturates the servos, as −3 does (both pass the linearisation:
        // `stability`'s tests).
        for k2 in [-2.0, -3.0] {
            let (sys, g) = lagging(k2);
            let e = check(&sys, g, 0.5).expect_err("a limit cycle");
            assert!(
                e.starts_with("cycles: from ") && e.contains("servo rate-limited"),
                "{e}"
            );
        }
    }

    #[test]
    fn with_a_fast_servo_the_same_gain_settles() {
        // The cause is the rate limit: 50 m/s instead of 0.5 settles.
        let mut p = params(ThrustReaction::Guide, IsolationMode::Active);
        p.servo.time_constant_s = 0.002;
        p.servo.rate_m_s = 50.0;
        let sys = System::new(p).expect("stands");
        let g = [Gains {
            carrier: -1.0,
            platform: -3.0,
        }; 2];
        assert_eq!(check(&sys, g, 0.5), Ok(()));
    }
}
