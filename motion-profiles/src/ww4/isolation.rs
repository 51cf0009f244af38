//! The platform's vibro-isolation (seed 004, sec. 4): each of the two
//! mounts is a Voigt-Kelvin element (spring and damper,
//! [`super::launcher::MountParams`]) whose lower end sits on a servo in
//! series with it (the hybrid mount, devices US11 and US12, each with its
//! own controller, independent of the other).
//!
//! The lower end of mount `i` is at `s_i = y_ci + u_i`: the carrier's
//! displacement there plus the servo's stroke (decided, the paper gives no
//! sign: a positive stroke extends the servo and raises the element's
//! lower end). The control law is the paper's,
//! `u_i = k_s1i y_ci + k_s2i y_pi`, with `y_ci` the carrier's and
//! `y_pi = y + x_i sin a` the platform's displacement at the mount. So
//! `k_s1 = −1` cancels the carrier's motion at the element's lower end and
//! `k_s2 < 0` stiffens the mount against the platform's own motion; with
//! an ideal servo the element's deflection is
//! `(1 − k_s2) y_pi − (1 + k_s1) y_ci`: the mount is stable only for
//! `k_s2 < 1`, and the lag of a real servo lowers that bound
//! ([`super::stability`] checks the loop).
//!
//! Measurement (the paper: two accelerometers and a double integrator per
//! device): here the displacements are taken as measured exactly. A real
//! accelerometer with an integrator drifts with its bias (`½ b t²`), so a
//! real loop integrates through a high-pass (a leaky double integrator):
//! below its corner the measured displacement loses gain and leads in
//! phase, which takes the carrier's slow motion (a long road wave, a
//! slope) out of the compensation. Not modelled (NOTES.md, issue 15).
//!
//! The servo itself (the paper gives none; `assumed:` in the profile): a
//! first-order lag `τ u̇ = u_cmd − u`, its rate limited to `±v_max` and its
//! stroke to `±u_max`; `τ = 0` is the ideal servo (`u = u_cmd`, clamped to
//! the stroke), the limit case. Modes: `passive` commands `u_cmd = 0` (the
//! servo centred: switched from active, it returns through its lag);
//! `active` the control law; `off-faulted` holds the stroke where it was
//! (the servo stuck).

/// The mounts' mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IsolationMode {
    /// The servos centred: Voigt-Kelvin mounts alone.
    Passive,
    /// The hybrid mount: the control law drives the servos.
    Active,
    /// The servos stuck at their last strokes.
    OffFaulted,
}

impl IsolationMode {
    /// Its name in profiles and commands.
    pub fn name(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::Active => "active",
            Self::OffFaulted => "off-faulted",
        }
    }

    /// The mode a name gives.
    pub fn parse(s: &str) -> Option<Self> {
        [Self::Passive, Self::Active, Self::OffFaulted]
            .into_iter()
            .find(|m| m.name() == s)
    }

    /// Its code on the wire (the `set-isolation` command's argument).
    pub fn code(self) -> u8 {
        match self {
            Self::Passive => 0,
            Self::Active => 1,
            Self::OffFaulted => 2,
        }
    }

    /// The mode a wire code gives.
    pub fn from_code(c: u8) -> Option<Self> {
        [Self::Passive, Self::Active, Self::OffFaulted]
            .into_iter()
            .find(|m| m.code() == c)
    }
}

/// One mount's controller gains.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gains {
    /// `k_s1`: on the carrier's displacement at the mount.
    pub carrier: f64,
    /// `k_s2`: on the platform's displacement at the mount.
    pub platform: f64,
}

/// The two devices' gains from a command's four (`k_s1` front, rear,
/// `k_s2` front, rear).
pub fn device_gains(g: [f64; 4]) -> [Gains; 2] {
    [
        Gains {
            carrier: g[0],
            platform: g[2],
        },
        Gains {
            carrier: g[1],
            platform: g[3],
        },
    ]
}

/// The servos (both alike).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoParams {
    /// Time constant `τ`, s (0: ideal).
    pub time_constant_s: f64,
    /// Stroke limit `u_max`, m (either way from centre).
    pub stroke_m: f64,
    /// Rate limit `v_max`, m/s.
    pub rate_m_s: f64,
}

/// What one mount's servo sees: the carrier's and the platform's
/// displacements at the mount and their rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measured {
    /// `y_ci`, m.
    pub carrier_m: f64,
    /// `ẏ_ci`, m/s.
    pub carrier_rate_m_s: f64,
    /// `y_pi`, m.
    pub platform_m: f64,
    /// `ẏ_pi`, m/s.
    pub platform_rate_m_s: f64,
}

/// One servo: its stroke now (`u`, the state) gives the stroke to apply
/// and its rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Servo {
    /// Parameters.
    pub params: ServoParams,
    /// Gains.
    pub gains: Gains,
}

impl Servo {
    /// The commanded stroke in `mode`.
    fn command(&self, mode: IsolationMode, m: &Measured) -> (f64, f64) {
        match mode {
            IsolationMode::Active => (
                self.gains.carrier * m.carrier_m + self.gains.platform * m.platform_m,
                self.gains.carrier * m.carrier_rate_m_s + self.gains.platform * m.platform_rate_m_s,
            ),
            _ => (0.0, 0.0),
        }
    }

    /// The stroke acting and its rate, from the state `u` (the stroke at
    /// the step's start for the ideal servo, whose stroke is algebraic).
    pub fn stroke(&self, mode: IsolationMode, u: f64, m: &Measured) -> (f64, f64) {
        let p = &self.params;
        if mode == IsolationMode::OffFaulted {
            return (u, 0.0);
        }
        let (cmd, cmd_rate) = self.command(mode, m);
        if p.time_constant_s <= 0.0 {
            let u = cmd.clamp(-p.stroke_m, p.stroke_m);
            let rate = if cmd.abs() >= p.stroke_m {
                0.0
            } else {
                cmd_rate
            };
            return (u, rate);
        }
        let mut rate = ((cmd - u) / p.time_constant_s).clamp(-p.rate_m_s, p.rate_m_s);
        if (u >= p.stroke_m && rate > 0.0) || (u <= -p.stroke_m && rate < 0.0) {
            rate = 0.0;
        }
        (u.clamp(-p.stroke_m, p.stroke_m), rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn servo(tau: f64) -> Servo {
        Servo {
            params: ServoParams {
                time_constant_s: tau,
                stroke_m: 0.02,
                rate_m_s: 0.2,
            },
            gains: Gains {
                carrier: -1.0,
                platform: -0.5,
            },
        }
    }

    const M: Measured = Measured {
        carrier_m: 0.004,
        carrier_rate_m_s: 0.05,
        platform_m: 0.002,
        platform_rate_m_s: -0.01,
    };

    #[test]
    fn the_ideal_servo_applies_the_control_law_within_its_stroke() {
        let s = servo(0.0);
        let (u, r) = s.stroke(IsolationMode::Active, 0.0, &M);
        assert!((u - (-0.004 - 0.001)).abs() < 1e-15, "{u}");
        assert!((r - (-0.05 + 0.005)).abs() < 1e-15, "{r}");
        let far = Measured {
            carrier_m: 0.1,
            ..M
        };
        assert_eq!(s.stroke(IsolationMode::Active, 0.0, &far), (-0.02, 0.0));
        assert_eq!(s.stroke(IsolationMode::Passive, 0.01, &M), (0.0, 0.0));
    }

    #[test]
    fn a_real_servo_lags_is_rate_limited_stops_at_its_ends_and_can_stick() {
        let s = servo(0.01);
        // 5 mm to go in 10 ms: 0.5 m/s asked, 0.2 m/s allowed.
        let (_, r) = s.stroke(IsolationMode::Active, 0.0, &M);
        assert_eq!(r, -0.2);
        let (_, r) = s.stroke(IsolationMode::Active, -0.0049, &M);
        assert!((r - (-0.01)).abs() < 1e-12, "{r}");
        // Passive: back to centre.
        assert!(s.stroke(IsolationMode::Passive, 0.001, &M).1 < 0.0);
        // At its end it goes no farther.
        let far = Measured {
            carrier_m: 0.1,
            ..M
        };
        assert_eq!(s.stroke(IsolationMode::Active, -0.02, &far).1, 0.0);
        // Stuck: where it was.
        assert_eq!(s.stroke(IsolationMode::OffFaulted, 0.013, &M), (0.013, 0.0));
    }

    #[test]
    fn a_commands_four_gains_go_to_their_devices() {
        let [front, rear] = device_gains([1.0, 2.0, 3.0, 4.0]);
        assert_eq!((front.carrier, front.platform), (1.0, 3.0));
        assert_eq!((rear.carrier, rear.platform), (2.0, 4.0));
    }

    #[test]
    fn modes_round_trip_by_name_and_code() {
        for m in [
            IsolationMode::Passive,
            IsolationMode::Active,
            IsolationMode::OffFaulted,
        ] {
            assert_eq!(IsolationMode::parse(m.name()), Some(m));
            assert_eq!(IsolationMode::from_code(m.code()), Some(m));
        }
        assert_eq!(IsolationMode::parse("hybrid"), None);
        assert_eq!(IsolationMode::from_code(7), None);
    }
}
