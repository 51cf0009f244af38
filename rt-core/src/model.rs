//! The `Model` trait: one launch-dynamics model driven by the executive.
//!
//! Lifecycle (DESIGN.md, style rule 1): a model is built from validated
//! parameters by its own `new(params) -> Result<Self, _>`, which allocates
//! everything it will ever need. From then on only [`Model::step`] and the
//! command methods run on the real-time thread; none of them allocates, locks,
//! does I/O or fails. The shape covers the four seed systems:
//!
//! - linear models with exact discretisation (MFU, seed 002): state is a
//!   fixed vector, `step` is a matrix–vector product;
//! - nonlinear models with fixed-step RK4 and sub-steps (BM-21 tyres, seeds
//!   000/001): `step` sub-steps internally; salvo programs started by
//!   [`Model::fire`] and reported through `shot_index`/`firing_phase`;
//! - time-varying mass (WW-4, seed 004): the mass update is part of the state;
//! - impacts and shot cycles (AGS-17, seed 003): events are located inside a
//!   step by the model and show in the output's phase and shot index.
//!
//! Models never read a clock: the executive hands them the tick.

use crate::frame::BodyKinematics;

/// What a model reports for one tick (the executive adds the header).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelOutput {
    /// Truck body kinematics (REP-103, see [`crate::frame`]).
    pub truck: BodyKinematics,
    /// Launcher kinematics.
    pub launcher: BodyKinematics,
    /// Launches since the last reset.
    pub shot_index: u32,
    /// Model-defined firing phase, 0 = no launch force acting.
    pub firing_phase: u32,
}

impl Default for ModelOutput {
    fn default() -> Self {
        Self {
            truck: BodyKinematics::at_rest(),
            launcher: BodyKinematics::at_rest(),
            shot_index: 0,
            firing_phase: 0,
        }
    }
}

impl ModelOutput {
    /// Every kinematic value finite.
    pub fn is_finite(&self) -> bool {
        self.truck.is_finite() && self.launcher.is_finite()
    }
}

/// The launcher's state as a round leaves its tube, for the flight that
/// follows off the loop thread (angles and rates in the launcher's earth
/// frame: x downrange at zero traverse, y left, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoundExit {
    /// The round's place in the salvo since the last reset, from 1.
    pub round: u32,
    /// The tube it left, from 1.
    pub tube: u32,
    /// When in the step that reports it the round left: ns after the
    /// step's start (0 < offset ≤ the tick).
    pub offset_ns: u64,
    /// The laying the round was fired at (the aim): elevation, rad…
    pub laid_elevation_rad: f64,
    /// …and traverse, rad, positive to the right seen from behind.
    pub laid_traverse_rad: f64,
    /// Tube elevation above the horizontal at exit (the vehicle's motion
    /// included), rad.
    pub elevation_rad: f64,
    /// Tube traverse at exit, rad, positive to the right seen from behind.
    pub traverse_rad: f64,
    /// Tube pitch rate at exit, rad/s, positive muzzle up.
    pub pitch_rate_rad_s: f64,
    /// Tube yaw rate at exit, rad/s, positive to the right.
    pub yaw_rate_rad_s: f64,
    /// Velocity of the muzzle at exit (the launcher's own motion), m/s.
    pub tip_velocity_m_s: [f64; 3],
    /// Muzzle height above the ground, m.
    pub height_m: f64,
    /// The round's speed along the barrel relative to it as it leaves,
    /// m/s (0: the model does not compute it — the BM-21's rockets, whose
    /// exit speed is their flight model's).
    pub muzzle_velocity_m_s: f64,
    /// The highest chamber pressure of the round's shot, Pa (0: no
    /// chamber — rockets).
    pub peak_pressure_pa: f64,
    /// Time from the round's ignition to its exit, s (0: not modelled).
    pub time_in_bore_s: f64,
}

impl RoundExit {
    /// Every value finite.
    pub fn is_finite(&self) -> bool {
        [
            self.laid_elevation_rad,
            self.laid_traverse_rad,
            self.elevation_rad,
            self.traverse_rad,
            self.pitch_rate_rad_s,
            self.yaw_rate_rad_s,
            self.height_m,
            self.muzzle_velocity_m_s,
            self.peak_pressure_pa,
            self.time_in_bore_s,
        ]
        .iter()
        .chain(&self.tip_velocity_m_s)
        .all(|v| v.is_finite())
    }
}

/// Where a round flown from a [`RoundExit`] lands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoundImpact {
    /// The exit it was flown from.
    pub exit: RoundExit,
    /// Range along the horizontal direction of the laid tube (the aim), m.
    pub range_m: f64,
    /// Lateral deviation from that direction at impact, m, positive to the
    /// right (seed 001's LD sign: negative = left).
    pub deviation_m: f64,
    /// Time from exit to impact, s.
    pub time_of_flight_s: f64,
    /// Highest point above the ground, m.
    pub apex_m: f64,
}

/// Why a model refused a command at a tick boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelRefusal {
    /// Too many launch forces would act at once (fixed capacity of the state).
    TooManyActiveLaunches {
        /// The capacity.
        capacity: u32,
    },
    /// The model's magazine or salvo program allows no further launch.
    NoRoundsLeft,
    /// The model has no laying of this number.
    UnknownLaying {
        /// The laying asked for.
        laying: u8,
    },
    /// A launch at another laying while a launch force still acts (the
    /// launcher is re-laid only between launches).
    LayingWhileFiring,
    /// The weapon has a stoppage (a [`Stoppage`] was reported): a reset
    /// clears it.
    Stoppage,
    /// The model has no vibro-isolation to set.
    NoIsolation,
    /// An isolation mode the model does not know.
    UnknownIsolationMode {
        /// The mode's code.
        mode: u8,
    },
}

/// Why an automatic weapon's cycle stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StoppageKind {
    /// The grenade did not leave the bore (the charge too weak, or the
    /// breech opened before it left).
    ProjectileStuck,
    /// The returning bolt stalled before it closed.
    BoltStalled,
    /// The bolt's recoil was too short to feed the next round.
    ShortRecoil,
}

impl std::fmt::Display for StoppageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::ProjectileStuck => "the projectile did not leave the bore",
            Self::BoltStalled => "the bolt did not return to battery",
            Self::ShortRecoil => "a short recoil: no round fed",
        })
    }
}

/// Which end stop was struck.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopKind {
    /// An isolation mount's element reached the end of its travel (the
    /// WW-4's mounts: 0 front, 1 rear).
    MountTravel {
        /// The mount.
        mount: u8,
    },
    /// An automatic weapon's bolt at the rear stop of its stroke (the
    /// AGS-17's buffer did not stop it first).
    BoltRear,
}

impl std::fmt::Display for StopKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::MountTravel { mount } => write!(
                f,
                "the {} mount's travel",
                if *mount == 0 { "front" } else { "rear" }
            ),
            Self::BoltRear => write!(f, "the bolt's rear stop"),
        }
    }
}

/// A physical end stop struck: the motion went as far as the hardware
/// lets it (a sign that a setting or a launch asks too much of it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopStrike {
    /// Which stop.
    pub stop: StopKind,
    /// The closing speed at contact, m/s.
    pub speed_m_s: f64,
    /// When in the step that reports it, ns after the step's start.
    pub offset_ns: u64,
}

/// A step of an automatic weapon's cycle ([`Mechanism`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MechanismKind {
    /// The bolt closed (back in battery, at rest): the round's cycle is
    /// over.
    BoltClosed,
    /// The returning bolt fed the next round from the belt.
    RoundFed,
}

impl std::fmt::Display for MechanismKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::BoltClosed => "bolt closed",
            Self::RoundFed => "round fed",
        })
    }
}

/// A step of an automatic weapon's cycle (the AGS-17's free bolt).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mechanism {
    /// What happened.
    pub kind: MechanismKind,
    /// The round whose cycle it belongs to, from 1.
    pub round: u32,
    /// The bolt's speed just before, m/s.
    pub speed_m_s: f64,
    /// `BoltClosed`: the round's cycle, from its ignition to the moment
    /// the closed bolt lets the next round fire (the firing delay
    /// included): the interval of a burst, known after a single shot
    /// too; 0 otherwise.
    pub cycle_s: f64,
    /// When in the step that reports it, ns after the step's start.
    pub offset_ns: u64,
}

/// A stoppage of an automatic weapon: the burst ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stoppage {
    /// The round it happened with (its place since the last reset, from 1).
    pub round: u32,
    /// What happened.
    pub kind: StoppageKind,
    /// When in the step that reports it, ns after the step's start.
    pub offset_ns: u64,
}

impl std::fmt::Display for ModelRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooManyActiveLaunches { capacity } => {
                write!(f, "more than {capacity} launch forces would act at once")
            }
            Self::NoRoundsLeft => write!(f, "no rounds left"),
            Self::UnknownLaying { laying } => write!(f, "the model has no laying {laying}"),
            Self::LayingWhileFiring => write!(
                f,
                "the launcher cannot be re-laid while a launch is under way"
            ),
            Self::Stoppage => write!(f, "the weapon has a stoppage: reset to clear it"),
            Self::NoIsolation => write!(f, "the model has no vibro-isolation to set"),
            Self::UnknownIsolationMode { mode } => {
                write!(
                    f,
                    "isolation mode {mode} is not passive (0), active (1) or off-faulted (2)"
                )
            }
        }
    }
}

/// A linearised second-order model `M q'' + C q' + K q = F`, for eigen-analysis.
#[derive(Clone, Debug)]
pub struct LinearisedModel {
    /// Names of the generalised coordinates, with units (`"q1 front unsprung [m]"`).
    pub coordinates: Vec<String>,
    /// Mass matrix M.
    pub mass: nalgebra::DMatrix<f64>,
    /// Damping matrix C.
    pub damping: nalgebra::DMatrix<f64>,
    /// Stiffness matrix K.
    pub stiffness: nalgebra::DMatrix<f64>,
}

/// A launch-dynamics model. See the module documentation for the contract.
pub trait Model: Send {
    /// The complete dynamic state: fixed size, `Copy`, recordable and restorable.
    type State: Copy + Send + 'static;

    /// Short name of the model (`"mfu"`).
    fn name(&self) -> &'static str;

    /// The tick length the model was discretised for, ns.
    fn dt_ns(&self) -> u64;

    /// Writes the output at the current tick's time `t_k` into `out`, then
    /// advances the state to `t_k + dt`. Cannot fail; must not allocate.
    fn step(&mut self, out: &mut ModelOutput);

    /// Starts a launch at the current tick boundary.
    fn fire(&mut self) -> Result<(), ModelRefusal>;

    /// Starts a launch at laying `laying` (a firing program's elevation and
    /// traverse; 0 = the profile's, as [`Model::fire`]). Models with one
    /// laying keep the default, which refuses any other.
    fn fire_laid(&mut self, laying: u8) -> Result<(), ModelRefusal> {
        match laying {
            0 => self.fire(),
            _ => Err(ModelRefusal::UnknownLaying { laying }),
        }
    }

    /// Stops any launch program in progress (forces already acting run out:
    /// a missile that has left cannot be called back).
    fn abort(&mut self);

    /// Returns to rest at static equilibrium and forgets every launch.
    fn reset(&mut self);

    /// A copy of the state.
    fn state(&self) -> Self::State;

    /// Restores a state taken with [`Model::state`].
    fn restore(&mut self, state: &Self::State);

    /// Whether every value of the state is finite.
    fn state_is_finite(&self) -> bool;

    /// The model linearised about static equilibrium, for `launchsim modes`.
    fn linearised(&self) -> LinearisedModel;

    /// A round that left its tube during the last [`Model::step`], oldest
    /// first; `None` when there is none left to report. Called by the
    /// executive after every step until it gives `None`; must not allocate.
    /// Models without rounds to fly keep the default.
    fn take_round_exit(&mut self) -> Option<RoundExit> {
        None
    }

    /// Sets the vibro-isolation's mode and gains at this tick boundary
    /// (checked before: see [`crate::command::CommandKind::SetIsolation`]);
    /// must not allocate. Models without one keep the default, which
    /// refuses.
    fn set_isolation(&mut self, _setting: &IsolationSetting) -> Result<(), ModelRefusal> {
        Err(ModelRefusal::NoIsolation)
    }

    /// A stoppage of the weapon's cycle during the last [`Model::step`]
    /// (as [`Model::take_round_exit`]); models without a cycle keep the
    /// default.
    fn take_stoppage(&mut self) -> Option<Stoppage> {
        None
    }

    /// An end stop struck during the last [`Model::step`], one a call
    /// until `None` (as [`Model::take_round_exit`]); models without stops
    /// keep the default.
    fn take_stop_strike(&mut self) -> Option<StopStrike> {
        None
    }

    /// A step of the weapon's cycle during the last [`Model::step`], one a
    /// call until `None`, oldest first; models without a mechanism keep
    /// the default.
    fn take_mechanism(&mut self) -> Option<Mechanism> {
        None
    }
}

/// A `set-isolation` command's content: plain integers, so that commands
/// stay `Eq`, `Ord` and `Hash` and travel bit for bit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct IsolationSetting {
    /// The mode: 0 passive, 1 active, 2 off-faulted (the servos stuck).
    pub mode: u8,
    /// The gains, if changed: `k_s1` front and rear, `k_s2` front and rear,
    /// as `f64` bit patterns.
    pub gains_bits: Option<[u64; 4]>,
}

impl IsolationSetting {
    /// The mode `mode` with `gains` (`k_s1` front, rear, `k_s2` front, rear)
    /// or the gains in force.
    pub fn new(mode: u8, gains: Option<[f64; 4]>) -> Self {
        Self {
            mode,
            gains_bits: gains.map(|g| g.map(f64::to_bits)),
        }
    }

    /// The gains, if given.
    pub fn gains(&self) -> Option<[f64; 4]> {
        self.gains_bits.map(|g| g.map(f64::from_bits))
    }

    /// The mode's name.
    pub fn mode_name(&self) -> &'static str {
        match self.mode {
            0 => "passive",
            1 => "active",
            2 => "off-faulted",
            _ => "unknown",
        }
    }
}

impl std::fmt::Display for IsolationSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "isolation {}", self.mode_name())?;
        if let Some(g) = self.gains() {
            write!(
                f,
                ", k_s1 {}/{}, k_s2 {}/{} (front/rear)",
                g[0], g[1], g[2], g[3]
            )?;
        }
        Ok(())
    }
}
