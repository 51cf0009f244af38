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
}

impl std::fmt::Display for ModelRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooManyActiveLaunches { capacity } => {
                write!(f, "more than {capacity} launch forces would act at once")
            }
            Self::NoRoundsLeft => write!(f, "no rounds left"),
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
}
