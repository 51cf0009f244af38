//! Launch excitation: a parameterised force pulse.
//!
//! Seed 002 models the first launch stage as "a force pulse of 0.05 s
//! duration" applied as a generalised force on the launcher angle φ2 (its
//! last equation of motion); it gives neither shape nor amplitude
//! (../shared/notes/models.md). The profile chooses the shape; the amplitude
//! is calibrated against the paper's Fig. 5 (see `mfu.toml`).

use serde::Deserialize;

/// Shape of the pulse on `[0, T)`, peak 1.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum PulseShape {
    /// 1 on `[0, T)`: the hardest excitation (angular accelerations jump).
    Rectangular,
    /// `sin(π t / T)`.
    HalfSine,
    /// `sin²(π t / T)`: zero slope at both ends, the gentlest.
    Haversine,
}

impl PulseShape {
    /// The shape at `t` seconds after the start, for a pulse of `duration_s`.
    pub fn at(self, t: f64, duration_s: f64) -> f64 {
        if !(0.0..duration_s).contains(&t) {
            return 0.0;
        }
        let x = std::f64::consts::PI * t / duration_s;
        match self {
            Self::Rectangular => 1.0,
            Self::HalfSine => x.sin(),
            Self::Haversine => x.sin().powi(2),
        }
    }

    /// Name as in profiles.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rectangular => "rectangular",
            Self::HalfSine => "half-sine",
            Self::Haversine => "haversine",
        }
    }
}

/// The `[launch]` table of a profile.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LaunchPulse {
    /// Shape of the pulse.
    pub shape: PulseShape,
    /// Duration T, s.
    pub duration_s: f64,
    /// Peak generalised force on the launcher angle, N·m (sign: direction of φ2).
    pub amplitude_n_m: f64,
}

impl LaunchPulse {
    /// The force at `t` seconds after the start, N·m.
    pub fn at(&self, t: f64) -> f64 {
        self.amplitude_n_m * self.shape.at(t, self.duration_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_peak_at_one_and_vanish_outside() {
        for s in [
            PulseShape::Rectangular,
            PulseShape::HalfSine,
            PulseShape::Haversine,
        ] {
            assert!((s.at(0.025, 0.05) - 1.0).abs() < 1e-12, "{s:?}");
            assert_eq!(s.at(0.05, 0.05), 0.0);
            assert_eq!(s.at(-1e-9, 0.05), 0.0);
        }
    }
}
