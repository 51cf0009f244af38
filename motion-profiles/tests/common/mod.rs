//! What the platform tests check on every tick, from the outside: the
//! setpoint against every limit of the profile, and the promises of the
//! platform's states (README, `rt_core::cueing` stage docs) against the
//! commands given. Used by the property tests and the state-machine fuzzer.

#![allow(dead_code)] // each test binary uses its part

use rt_core::cueing::{
    Cueing, PlatformCommand, PlatformConfig, PlatformRefusal, PlatformState, Pose,
};
use rt_core::frame::{BodyKinematics, PlatformSetpoint};

/// Vehicle motion from six numbers: specific force beyond gravity (m/s²)
/// and angular acceleration (rad/s²), with an angular velocity of 1 % of
/// the latter (a lever-arm term for the cueing point).
pub fn kinematics(v: &[f64; 6]) -> BodyKinematics {
    let mut b = BodyKinematics::at_rest();
    b.specific_force_m_per_s2 = [v[0], v[1], 9.80665 + v[2]];
    b.angular_acceleration_rad_per_s2 = [v[3], v[4], v[5]];
    b.angular_velocity_rad_per_s = [0.01 * v[3], 0.01 * v[4], 0.01 * v[5]];
    b
}

/// The six numbers of a huge input of size `x`, signs mixed.
pub fn huge(x: f64) -> [f64; 6] {
    [x, -x, x, x, -x, x]
}

/// Non-finite input on three axes.
pub const NOT_FINITE: [f64; 6] = [f64::NAN, 0.0, f64::INFINITY, 0.0, f64::NAN, 0.0];

/// A small deterministic generator (xorshift64*), so that a failing case is
/// its seed.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// Seeded (never 0).
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Next 64 bits.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Log-uniform in [lo, hi].
    pub fn log(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }
    /// 0 ..= n − 1.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    /// True with probability p.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// The largest share of each limit a run used (1 = at the limit).
#[derive(Clone, Copy, Debug, Default)]
pub struct Worst {
    /// Position within the DOF range (|p| over the limit on its side).
    pub position: f64,
    /// DOF velocity.
    pub velocity: f64,
    /// DOF acceleration.
    pub acceleration: f64,
    /// DOF jerk (difference of consecutive accelerations).
    pub jerk: f64,
    /// Stroke: distance from mid-stroke over half the usable stroke (1 =
    /// at the end-stop cushion).
    pub stroke: f64,
    /// Actuator velocity, acceleration, jerk (finite differences).
    pub actuator_velocity: f64,
    /// .
    pub actuator_acceleration: f64,
    /// .
    pub actuator_jerk: f64,
    /// Park: measured time from the command to parked over `park_time_s`.
    pub park: f64,
    /// E-stop: the same.
    pub estop: f64,
}

impl Worst {
    /// Every share at most that of `o` or this.
    pub fn merge(&mut self, o: &Worst) {
        let m = |a: &mut f64, b: f64| *a = a.max(b);
        m(&mut self.position, o.position);
        m(&mut self.velocity, o.velocity);
        m(&mut self.acceleration, o.acceleration);
        m(&mut self.jerk, o.jerk);
        m(&mut self.stroke, o.stroke);
        m(&mut self.actuator_velocity, o.actuator_velocity);
        m(&mut self.actuator_acceleration, o.actuator_acceleration);
        m(&mut self.actuator_jerk, o.actuator_jerk);
        m(&mut self.park, o.park);
        m(&mut self.estop, o.estop);
    }

    /// One line for the figures.
    pub fn line(&self) -> String {
        format!(
            "position {:.6} velocity {:.6} acceleration {:.6} jerk {:.6} stroke {:.6} actuator velocity {:.6} acceleration {:.6} jerk {:.6} park/park_time {:.4} e-stop/park_time {:.4}",
            self.position,
            self.velocity,
            self.acceleration,
            self.jerk,
            self.stroke,
            self.actuator_velocity,
            self.actuator_acceleration,
            self.actuator_jerk,
            self.park,
            self.estop
        )
    }
}

/// How far past the usable stroke a length may round, m.
pub const USABLE_TOL_M: f64 = 1e-12;

/// Every limit of the profile, at every tick.
pub struct Checker {
    cfg: PlatformConfig,
    dt: f64,
    prev_a: Option<[f64; 6]>,
    lengths: [[f64; 6]; 4],
    n: usize,
    /// The shares used so far.
    pub worst: Worst,
}

/// `Err` with a message unless `ok`.
macro_rules! ensure {
    ($ok:expr, $($msg:tt)+) => {{
        let ok: bool = $ok;
        if !ok {
            return Err(format!($($msg)+));
        }
    }};
}

/// The pose, velocities and accelerations of a setpoint, relative to neutral.
pub fn pva(cfg: &PlatformConfig, sp: &PlatformSetpoint) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let h = cfg.geometry.neutral_height_m;
    (
        [
            sp.position_m[0],
            sp.position_m[1],
            sp.position_m[2] - h,
            sp.rpy_rad[0],
            sp.rpy_rad[1],
            sp.rpy_rad[2],
        ],
        [
            sp.velocity_m_per_s[0],
            sp.velocity_m_per_s[1],
            sp.velocity_m_per_s[2],
            sp.rpy_rate_rad_per_s[0],
            sp.rpy_rate_rad_per_s[1],
            sp.rpy_rate_rad_per_s[2],
        ],
        [
            sp.acceleration_m_per_s2[0],
            sp.acceleration_m_per_s2[1],
            sp.acceleration_m_per_s2[2],
            sp.rpy_acceleration_rad_per_s2[0],
            sp.rpy_acceleration_rad_per_s2[1],
            sp.rpy_acceleration_rad_per_s2[2],
        ],
    )
}

impl Checker {
    /// For a stage on `cfg` at ticks of `dt` s.
    pub fn new(cfg: &PlatformConfig, dt: f64) -> Self {
        Self {
            cfg: cfg.clone(),
            dt,
            prev_a: None,
            lengths: [[0.0; 6]; 4],
            n: 0,
            worst: Worst::default(),
        }
    }

    /// One setpoint, given the previous ones.
    pub fn check(&mut self, k: u64, sp: &PlatformSetpoint) -> Result<(), String> {
        let (p, v, a) = pva(&self.cfg, sp);
        let w = &mut self.worst;
        for i in 0..6 {
            let l = &self.cfg.dof[i];
            ensure!(
                p[i].is_finite() && v[i].is_finite() && a[i].is_finite(),
                "tick {k} dof {i} not finite"
            );
            ensure!(
                p[i] >= l.min && p[i] <= l.max,
                "tick {k} dof {i} position {} outside [{}, {}]",
                p[i],
                l.min,
                l.max
            );
            w.position = w.position.max(if p[i] > 0.0 {
                p[i] / l.max
            } else {
                p[i] / l.min
            });
            ensure!(
                v[i].abs() <= l.velocity,
                "tick {k} dof {i} velocity {}",
                v[i]
            );
            w.velocity = w.velocity.max(v[i].abs() / l.velocity);
            ensure!(
                a[i].abs() <= l.acceleration * (1.0 + 1e-12),
                "tick {k} dof {i} acceleration {}",
                a[i]
            );
            w.acceleration = w.acceleration.max(a[i].abs() / l.acceleration);
            if let Some(pa) = self.prev_a {
                let j = (a[i] - pa[i]) / self.dt;
                ensure!(
                    j.abs() <= l.jerk * (1.0 + 1e-9),
                    "tick {k} dof {i} jerk {j} (limit {})",
                    l.jerk
                );
                w.jerk = w.jerk.max(j.abs() / l.jerk);
            }
        }
        ensure!(
            p[2] >= self.cfg.park_heave_m - 1e-12,
            "tick {k}: heave {} below the park pose {}",
            p[2],
            self.cfg.park_heave_m
        );
        self.prev_a = Some(a);
        let act = &self.cfg.actuators;
        let l = sp.actuator_length_m;
        ensure!(
            l == self.cfg.geometry.lengths(&p),
            "tick {k}: lengths are not the pose's"
        );
        let mid = 0.5 * (act.min_length_m + act.max_length_m);
        let half = 0.5 * (act.max_length_m - act.min_length_m) - self.cfg.stroke_margin_m;
        // The usable stroke, not the true one: the end-stop cushion is a
        // limit like any other (issue 29). 1 pm for the rounding of the
        // lengths' last bits.
        let (lo, hi) = (
            act.min_length_m + self.cfg.stroke_margin_m - USABLE_TOL_M,
            act.max_length_m - self.cfg.stroke_margin_m + USABLE_TOL_M,
        );
        for (i, li) in l.iter().enumerate() {
            ensure!(
                *li >= lo && *li <= hi,
                "tick {k} actuator {} length {li} m outside the usable stroke [{lo}, {hi}] m",
                i + 1
            );
            w.stroke = w.stroke.max((li - mid).abs() / half);
        }
        self.lengths = [self.lengths[1], self.lengths[2], self.lengths[3], l];
        self.n += 1;
        if self.n >= 4 {
            let [h3, h2, h1, h0] = &self.lengths;
            let dt = self.dt;
            for i in 0..6 {
                let v = (h0[i] - h1[i]) / dt;
                let a = (h0[i] - 2.0 * h1[i] + h2[i]) / (dt * dt);
                let j = (h0[i] - 3.0 * h1[i] + 3.0 * h2[i] - h3[i]) / (dt * dt * dt);
                ensure!(
                    v.abs() <= act.velocity,
                    "tick {k} actuator {i} velocity {v}"
                );
                ensure!(
                    a.abs() <= act.acceleration,
                    "tick {k} actuator {i} acceleration {a}"
                );
                ensure!(j.abs() <= act.jerk, "tick {k} actuator {i} jerk {j}");
                w.actuator_velocity = w.actuator_velocity.max(v.abs() / act.velocity);
                w.actuator_acceleration = w.actuator_acceleration.max(a.abs() / act.acceleration);
                w.actuator_jerk = w.actuator_jerk.max(j.abs() / act.jerk);
            }
        }
        Ok(())
    }
}

/// A park or e-stop command under way: parked by `deadline`.
#[derive(Clone, Copy, Debug)]
struct Pending {
    estop: bool,
    start: u64,
}

/// The promises of the states, watched from the commands given and the
/// setpoints that came out.
pub struct Promises {
    cfg: PlatformConfig,
    dt: f64,
    park: Pose,
    pending: Vec<Pending>,
    /// At an e-stop: per axis the distance from park it may reach (its
    /// distance then plus a bound on the brake's travel).
    estop_reach: Option<[f64; 6]>,
    /// In a descent: per axis the last distance from park and its side.
    descent: Option<([f64; 6], [f64; 6])>,
    /// The shares used (park and e-stop times).
    pub worst: Worst,
    /// Parks and e-stops completed.
    pub completed: u64,
    /// Descents that began from a pose tilted by more than 1° in roll or
    /// pitch.
    pub tilted_descents: u64,
}

impl Promises {
    /// For a stage built on `c`.
    pub fn new(c: &Cueing) -> Self {
        Self {
            cfg: c.config().clone(),
            dt: c.bounds().dt_s,
            park: c.config().park_pose(),
            pending: Vec::new(),
            estop_reach: None,
            descent: None,
            worst: Worst::default(),
            completed: 0,
            tilted_descents: 0,
        }
    }

    /// Applies `cmd` to `c` at tick `k` and checks the answer against the
    /// state it met.
    pub fn command(&mut self, c: &mut Cueing, k: u64, cmd: PlatformCommand) -> Result<(), String> {
        self.checked(c, k, cmd, |c| c.command(cmd))
    }

    /// Applies an output's report on its controller (issue 18): a fault is
    /// an e-stop and keeps the e-stop's promises; waiting and ready change
    /// only whether engage is refused.
    pub fn output(
        &mut self,
        c: &mut Cueing,
        k: u64,
        change: rt_core::cueing::OutputChange,
    ) -> Result<(), String> {
        if change.health != rt_core::cueing::OutputHealth::Fault {
            c.output(change);
            return Ok(());
        }
        self.checked(c, k, PlatformCommand::EStop, |c| {
            c.output(change);
            Ok(())
        })
    }

    fn checked(
        &mut self,
        c: &mut Cueing,
        k: u64,
        cmd: PlatformCommand,
        apply: impl FnOnce(&mut Cueing) -> Result<(), PlatformRefusal>,
    ) -> Result<(), String> {
        let before = c.state();
        let holding = c.interlock().holding().is_some();
        let r = apply(c);
        use PlatformState::*;
        match cmd {
            PlatformCommand::Engage => match before {
                EStop => ensure!(
                    r == Err(PlatformRefusal::EStopActive),
                    "tick {k}: engage during an e-stop gave {r:?}"
                ),
                Parking => ensure!(
                    r == Err(PlatformRefusal::Parking),
                    "tick {k}: engage while parking gave {r:?}"
                ),
                Parked if holding => ensure!(
                    matches!(
                        r,
                        Err(PlatformRefusal::Output { .. } | PlatformRefusal::InputFault)
                    ),
                    "tick {k}: engage with an output not ready gave {r:?}"
                ),
                _ => ensure!(
                    r.is_ok() || r == Err(PlatformRefusal::InputFault),
                    "tick {k}: engage refused: {r:?}"
                ),
            },
            PlatformCommand::Park | PlatformCommand::EStop => {
                ensure!(r.is_ok(), "tick {k}: {cmd:?} refused: {r:?}");
            }
        }
        let st = c.gate().state();
        match (cmd, before) {
            (PlatformCommand::Park, Engaging | Active) => self.pending.push(Pending {
                estop: false,
                start: k,
            }),
            (PlatformCommand::EStop, s) if s != Parked => {
                self.pending.push(Pending {
                    estop: true,
                    start: k,
                });
                // The brake's own stopping motion: the span the gate
                // certified for the state it met (inside every limit, by
                // the checker). An e-stop during a descent keeps it: no
                // motion away at all.
                let span = c.gate().braking_span();
                let descending = c.phase() == "descent";
                let reach = std::array::from_fn(|i| {
                    let now = (st[i].p - self.park[i]).abs();
                    if descending {
                        now + 1e-15
                    } else {
                        now.max((span[i].0 - self.park[i]).abs())
                            .max((span[i].1 - self.park[i]).abs())
                            + 1e-12
                    }
                });
                self.estop_reach = Some(match self.estop_reach {
                    // A second e-stop does not widen what the first allowed.
                    Some(r) => std::array::from_fn(|i| r[i].min(reach[i])),
                    None => reach,
                });
            }
            _ => {}
        }
        Ok(())
    }

    /// After the stage's tick `k`: every promise still kept.
    pub fn tick(&mut self, c: &mut Cueing, k: u64) -> Result<(), String> {
        let st = *c.gate().state();
        let dist: [f64; 6] = std::array::from_fn(|i| (st[i].p - self.park[i]).abs());
        let side: [f64; 6] = std::array::from_fn(|i| (st[i].p - self.park[i]).signum());
        let state = c.state();
        if let Some(r) = c.take_parked() {
            ensure!(
                r.ticks <= r.bound_ticks,
                "tick {k}: {:?} took {} ticks, its bound is {}",
                r.cause,
                r.ticks,
                r.bound_ticks
            );
        }
        if state == PlatformState::Parked {
            ensure!(
                st.iter()
                    .zip(&self.park)
                    .all(|(s, p)| s.p == *p && s.v == 0.0 && s.a == 0.0),
                "tick {k}: parked but not at rest at the park pose: {st:?}"
            );
            for p in self.pending.drain(..) {
                let frac = (k + 1 - p.start) as f64 * self.dt / self.cfg.park_time_s;
                let w = if p.estop {
                    &mut self.worst.estop
                } else {
                    &mut self.worst.park
                };
                *w = w.max(frac);
                self.completed += 1;
            }
            self.estop_reach = None;
            self.descent = None;
            return Ok(());
        }
        let limit = (self.cfg.park_time_s / self.dt).ceil() as u64;
        for p in &self.pending {
            ensure!(
                k + 1 - p.start <= limit,
                "tick {k}: the {} at tick {} has not parked within park_time_s = {} s",
                if p.estop { "e-stop" } else { "park" },
                p.start,
                self.cfg.park_time_s
            );
        }
        if let Some(reach) = self.estop_reach {
            for i in 0..6 {
                ensure!(
                    dist[i] <= reach[i],
                    "tick {k}: e-stop drove axis {i} to {} from park, beyond its stopping reach {} ({:?}, {})",
                    dist[i],
                    reach[i],
                    st[i],
                    c.phase()
                );
            }
        }
        if c.phase() == "descent" {
            if self.descent.is_none() && st[3].p.abs().max(st[4].p.abs()) > 1f64.to_radians() {
                self.tilted_descents += 1;
            }
            if let Some((d0, s0)) = self.descent {
                for i in 0..6 {
                    ensure!(
                        dist[i] <= d0[i] + 1e-15 && (side[i] == s0[i] || dist[i] == 0.0),
                        "tick {k}: the descent drove axis {i} away from park ({} after {}; {:?})",
                        dist[i],
                        d0[i],
                        st[i]
                    );
                }
            }
            self.descent = Some((dist, side));
        } else {
            self.descent = None;
        }
        Ok(())
    }
}
