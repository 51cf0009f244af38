//! MFU: the very short-range air-defence missile launcher on a light truck,
//! seed 002_16e1123e98a85160.txt ("Dynamics of the Missile Launch from the
//! Very Short-Range Mobile Firing Unit"), a 5-DOF linear half-car.
//!
//! # Coordinates
//! `q = [q1, q2, q3, φ1, φ2]`: front and rear unsprung vertical displacements
//! (m), body heave (m), body pitch (rad), launcher angle (rad), all from
//! static equilibrium (so gravity drops out).
//!
//! # Geometry (one for stiffness and damping alike)
//! With x forward and the body pitch φ1 positive nose down (REP-103 pitch
//! about +y), a body point at x moves vertically by `q3 − x·φ1`. The front
//! axle sits at `x = +a1`, the rear axle at `x = −a2`, the launcher's
//! vertical stand at `x = −a3` (behind the centre of mass: the paper says the
//! launcher sits closer to the rear axle). The launcher stand point is `a5`
//! from the launcher's revolute joint, so a launcher rotation φ2 moves it by
//! `a5·φ2·cos α0` vertically and `a5·φ2·sin α0` horizontally; the body's
//! horizontal mounting point is `b1` above the launcher's centre of mass and
//! moves by `b1·φ1`. Every spring and damper i stretches by `dᵢ·q`:
//!
//! | element | dᵢ · q |
//! | --- | --- |
//! | k1, c1 front tyre | q1 |
//! | k3, c3 rear tyre | q2 |
//! | k2, c2 front suspension | q1 − (q3 − a1 φ1) |
//! | k4, c4 rear suspension | q2 − (q3 + a2 φ1) |
//! | k5, c5 launcher horizontal mount | b1 φ1 − a5 sin α0 φ2 |
//! | k6, c6 launcher vertical mount | a5 cos α0 φ2 − (a3 φ1 + q3) |
//!
//! # Energies and the assembled model
//! - Kinetic, eq. (2): `Ek = ½m1 q1'² + ½m2 q2'² + ½m3 q3'² + ½m4 (q3'² + a7² φ2'²) + ½I3 φ1'²`,
//!   so `M = diag(m1, m2, m3 + m4, I3, m4 a7²)`.
//! - Potential, eq. (3): `Ep = Σ ½kᵢ (dᵢ·q)²`, so `K = Σ kᵢ dᵢ dᵢᵀ`.
//! - Dissipation, eq. (4): `D = Σ ½cᵢ (dᵢ·q')²`, so `C = Σ cᵢ dᵢ dᵢᵀ`.
//! - Lagrange, eq. (1): `M q'' + C q' + K q = e5 · F(t)`, F the launch
//!   pulse as a generalised force (moment, N·m) on φ2, as in the paper's last
//!   equation.
//!
//! # Printed terms corrected
//! - Eq. (3): the k2 and k4 brackets lack their squares (an energy must be
//!   quadratic; the printed equations of motion use them squared).
//! - Eq. (4): c2 and c4 use `q3' + a1 φ1'` and `q3' − a1 φ1'` where eq. (3)
//!   has `q3 − a1 φ1` and `q3 + a2 φ1` (the rear damper with the front lever
//!   a1, and flipped signs); c6 uses the lever a1 where eq. (3) has a5. One
//!   geometry, the table above, is used for both K and C.
//! - q3 equation: `(m3 + m3)` is `m3 + m4` (the launcher rides on the body
//!   heave in eq. (2)), and its spring and damper terms carry the wrong sign
//!   against the energies (∂Ep/∂q3 = −k2(…) − k4(…) − k6(…)).
//! - φ1 equation: the k4 group is `−k4 a2 (q2 − q3 − a2 φ1)`, the k6 group's
//!   factor is `cos α0` not `sin α0`, and the c2/c4 levers are a1 and a2 as in
//!   the potential.
//! - Table 1: I3 is printed in kg·m³; a moment of inertia is kg·m².
//! - a4 (centre of mass to the launcher's joint) and a6 (launcher length)
//!   appear in Table 1 but in no energy; they are not parameters here.
//!
//! # Integration
//! Exact: `x_{k+1} = Φ x_k + Σ_pulses A·g_j` with `Φ = exp(A dt)` and the
//! pulse's per-tick input integrals `g_j` precomputed at load for the
//! profile's shape ([`rt_core::discrete`]). Several launches may overlap (the
//! model is linear, their responses superpose) up to [`MAX_ACTIVE_PULSES`].
//!
//! # Output (REP-103)
//! Truck body: heave q3, pitch φ1. Launcher: heave q3 (eq. (2) carries the
//! launcher's translation on the body heave), pitch φ2 about +y, relative to
//! its static elevation α0. Accelerations are `M⁻¹(e5 F − C q' − K q)` at the
//! tick's time.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use serde::Deserialize;

use rt_core::discrete::{self, DiscretiseError, StateSpace};
use rt_core::frame::BodyKinematics;
use rt_core::model::{LinearisedModel, Model, ModelOutput, ModelRefusal};
use rt_core::time::dt_s;

use crate::check::SimSettings;
use crate::keys::Key;
use crate::pulse::LaunchPulse;

/// Number of generalised coordinates.
pub const DOF: usize = 5;
const N: usize = 2 * DOF;
/// Launch pulses that may act at once.
pub const MAX_ACTIVE_PULSES: usize = 8;
const INACTIVE: u32 = u32::MAX;

/// `[vehicle]`: masses, inertia, stiffness and damping (seed 002, Table 1).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MfuVehicle {
    /// m1, unsprung mass of the front axle, kg.
    pub front_unsprung_mass_kg: f64,
    /// m2, unsprung mass of the rear axle, kg.
    pub rear_unsprung_mass_kg: f64,
    /// m3, sprung mass (truck body), kg.
    pub body_mass_kg: f64,
    /// m4, launcher mass, kg.
    pub launcher_mass_kg: f64,
    /// I3, pitch moment of inertia of the body, kg·m².
    pub body_pitch_inertia_kg_m2: f64,
    /// k1, front tyre stiffness, N/m.
    pub front_tyre_stiffness_n_per_m: f64,
    /// c1, front tyre damping, N·s/m.
    pub front_tyre_damping_n_s_per_m: f64,
    /// k2, front suspension stiffness, N/m.
    pub front_suspension_stiffness_n_per_m: f64,
    /// c2, front suspension damping, N·s/m.
    pub front_suspension_damping_n_s_per_m: f64,
    /// k3, rear tyre stiffness, N/m.
    pub rear_tyre_stiffness_n_per_m: f64,
    /// c3, rear tyre damping, N·s/m.
    pub rear_tyre_damping_n_s_per_m: f64,
    /// k4, rear suspension stiffness, N/m.
    pub rear_suspension_stiffness_n_per_m: f64,
    /// c4, rear suspension damping, N·s/m.
    pub rear_suspension_damping_n_s_per_m: f64,
    /// k5, horizontal stiffness of the launcher mounting, N/m.
    pub launcher_horizontal_mount_stiffness_n_per_m: f64,
    /// c5, horizontal damping of the launcher mounting, N·s/m.
    pub launcher_horizontal_mount_damping_n_s_per_m: f64,
    /// k6, vertical stiffness of the launcher mounting, N/m.
    pub launcher_vertical_mount_stiffness_n_per_m: f64,
    /// c6, vertical damping of the launcher mounting, N·s/m.
    pub launcher_vertical_mount_damping_n_s_per_m: f64,
}

/// `[geometry]`: lever arms and the attack angle (seed 002, Table 1).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MfuGeometry {
    /// a1, front axle to the body's centre of mass, m.
    pub a1_front_axle_to_body_cg_m: f64,
    /// a2, rear axle to the body's centre of mass, m.
    pub a2_rear_axle_to_body_cg_m: f64,
    /// a3, body centre of mass to the launcher's vertical stand (rearwards), m.
    pub a3_body_cg_to_launcher_stand_m: f64,
    /// a5, launcher's vertical stand to its revolute joint, m.
    pub a5_launcher_stand_to_joint_m: f64,
    /// a7, launcher's centre of mass to its revolute joint, m.
    pub a7_launcher_cg_to_joint_m: f64,
    /// b1, launcher's centre of mass to its horizontal mounting elements, m.
    pub b1_launcher_cg_to_horizontal_mount_m: f64,
    /// α0, attack (elevation) angle of the launcher, degrees.
    pub attack_angle_deg: f64,
}

/// A whole MFU profile.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MfuProfile {
    /// Always `"mfu"`.
    pub model: String,
    /// One line on what the profile is.
    pub description: String,
    /// Executive settings.
    pub sim: SimSettings,
    /// Masses, stiffness, damping.
    pub vehicle: MfuVehicle,
    /// Lever arms and attack angle.
    pub geometry: MfuGeometry,
    /// The launch pulse.
    pub launch: LaunchPulse,
    /// Launch programs (`[[program]]`).
    #[serde(default, rename = "program")]
    pub programs: Vec<crate::program::ProgramSpec>,
}

/// Every key of an MFU profile, its unit and its admissible range
/// ([`crate::keys`]). Beyond positivity, what no light truck has: masses
/// of 1e-30 kg or stiffnesses of 1e300 N/m make a model no tick can
/// discretise.
pub const KEYS: &[Key] = &[
    Key::choice("model", &["mfu"], "the model"),
    crate::keys::DESCRIPTION,
    crate::keys::DT_NS,
    Key::num(
        "vehicle.front_unsprung_mass_kg",
        "kg",
        1.0,
        1e5,
        "m1, the front axle",
    ),
    Key::num(
        "vehicle.rear_unsprung_mass_kg",
        "kg",
        1.0,
        1e5,
        "m2, the rear axle",
    ),
    Key::num("vehicle.body_mass_kg", "kg", 10.0, 1e6, "m3, the body"),
    Key::num(
        "vehicle.launcher_mass_kg",
        "kg",
        1.0,
        1e6,
        "m4, the launcher",
    ),
    Key::num(
        "vehicle.body_pitch_inertia_kg_m2",
        "kg·m²",
        1.0,
        1e7,
        "J3, the body's pitch inertia",
    ),
    Key::num(
        "vehicle.front_tyre_stiffness_n_per_m",
        "N/m",
        1.0,
        1e10,
        "k1",
    ),
    Key::num(
        "vehicle.front_tyre_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "c1",
    ),
    Key::num(
        "vehicle.front_suspension_stiffness_n_per_m",
        "N/m",
        1.0,
        1e10,
        "k3",
    ),
    Key::num(
        "vehicle.front_suspension_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "c3",
    ),
    Key::num(
        "vehicle.rear_tyre_stiffness_n_per_m",
        "N/m",
        1.0,
        1e10,
        "k2",
    ),
    Key::num(
        "vehicle.rear_tyre_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "c2",
    ),
    Key::num(
        "vehicle.rear_suspension_stiffness_n_per_m",
        "N/m",
        1.0,
        1e10,
        "k4",
    ),
    Key::num(
        "vehicle.rear_suspension_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "c4",
    ),
    Key::num(
        "vehicle.launcher_horizontal_mount_stiffness_n_per_m",
        "N/m",
        1.0,
        1e10,
        "k5",
    ),
    Key::num(
        "vehicle.launcher_horizontal_mount_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "c5",
    ),
    Key::num(
        "vehicle.launcher_vertical_mount_stiffness_n_per_m",
        "N/m",
        1.0,
        1e10,
        "k6",
    ),
    Key::num(
        "vehicle.launcher_vertical_mount_damping_n_s_per_m",
        "N·s/m",
        0.0,
        1e8,
        "c6",
    ),
    Key::num("geometry.a1_front_axle_to_body_cg_m", "m", 0.01, 20.0, "a1"),
    Key::num("geometry.a2_rear_axle_to_body_cg_m", "m", 0.01, 20.0, "a2"),
    Key::num(
        "geometry.a3_body_cg_to_launcher_stand_m",
        "m",
        -20.0,
        20.0,
        "a3",
    ),
    Key::num(
        "geometry.a5_launcher_stand_to_joint_m",
        "m",
        0.01,
        20.0,
        "a5",
    ),
    Key::num("geometry.a7_launcher_cg_to_joint_m", "m", 0.01, 20.0, "a7"),
    Key::num(
        "geometry.b1_launcher_cg_to_horizontal_mount_m",
        "m",
        -10.0,
        10.0,
        "b1",
    ),
    Key::num(
        "geometry.attack_angle_deg",
        "°",
        0.0,
        90.0,
        "the launcher's elevation α",
    ),
    Key::choice(
        "launch.shape",
        &["rectangular", "half-sine", "haversine"],
        "the pulse's shape",
    ),
    Key::num("launch.duration_s", "s", 1e-4, 1.0, "the pulse's length T"),
    Key::num("launch.amplitude_n_m", "N·m", -1e9, 1e9, "its peak on φ2"),
];

impl MfuProfile {
    /// M, C, K and the input direction e, assembled from the energies (module doc).
    pub fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
        let v = &self.vehicle;
        let g = &self.geometry;
        let alpha = g.attack_angle_deg.to_radians();
        let (sa, ca) = alpha.sin_cos();
        let (a1, a2, a3, a5) = (
            g.a1_front_axle_to_body_cg_m,
            g.a2_rear_axle_to_body_cg_m,
            g.a3_body_cg_to_launcher_stand_m,
            g.a5_launcher_stand_to_joint_m,
        );
        let b1 = g.b1_launcher_cg_to_horizontal_mount_m;
        let d = |x: [f64; DOF]| DVector::from_row_slice(&x);
        // (stiffness, damping, stretch vector dᵢ) for every element.
        let elements = [
            (
                v.front_tyre_stiffness_n_per_m,
                v.front_tyre_damping_n_s_per_m,
                d([1.0, 0.0, 0.0, 0.0, 0.0]),
            ),
            (
                v.rear_tyre_stiffness_n_per_m,
                v.rear_tyre_damping_n_s_per_m,
                d([0.0, 1.0, 0.0, 0.0, 0.0]),
            ),
            (
                v.front_suspension_stiffness_n_per_m,
                v.front_suspension_damping_n_s_per_m,
                d([1.0, 0.0, -1.0, a1, 0.0]),
            ),
            (
                v.rear_suspension_stiffness_n_per_m,
                v.rear_suspension_damping_n_s_per_m,
                d([0.0, 1.0, -1.0, -a2, 0.0]),
            ),
            (
                v.launcher_horizontal_mount_stiffness_n_per_m,
                v.launcher_horizontal_mount_damping_n_s_per_m,
                d([0.0, 0.0, 0.0, b1, -a5 * sa]),
            ),
            (
                v.launcher_vertical_mount_stiffness_n_per_m,
                v.launcher_vertical_mount_damping_n_s_per_m,
                d([0.0, 0.0, -1.0, -a3, a5 * ca]),
            ),
        ];
        let mut k = DMatrix::zeros(DOF, DOF);
        let mut c = DMatrix::zeros(DOF, DOF);
        for (ki, ci, di) in &elements {
            let ddt = di * di.transpose();
            k += &ddt * *ki;
            c += &ddt * *ci;
        }
        let a7 = g.a7_launcher_cg_to_joint_m;
        let m = DMatrix::from_diagonal(&DVector::from_row_slice(&[
            v.front_unsprung_mass_kg,
            v.rear_unsprung_mass_kg,
            v.body_mass_kg + v.launcher_mass_kg,
            v.body_pitch_inertia_kg_m2,
            v.launcher_mass_kg * a7 * a7,
        ]));
        let e = d([0.0, 0.0, 0.0, 0.0, 1.0]);
        (m, c, k, e)
    }
}

/// The recordable state of the MFU model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MfuState {
    /// `[q; q']`.
    pub x: [f64; N],
    /// Ticks since each active pulse started (`u32::MAX` = slot free).
    pub pulse_ticks: [u32; MAX_ACTIVE_PULSES],
    /// Launches since the last reset.
    pub shots: u32,
}

impl Default for MfuState {
    fn default() -> Self {
        Self {
            x: [0.0; N],
            pulse_ticks: [INACTIVE; MAX_ACTIVE_PULSES],
            shots: 0,
        }
    }
}

/// The MFU model, discretised for one dt.
pub struct MfuModel {
    profile: MfuProfile,
    dt_ns: u64,
    phi: SMatrix<f64, N, N>,
    /// Amplitude-scaled input integral of each tick of the pulse.
    pulse_g: Vec<SVector<f64, N>>,
    /// Force at the start of each tick of the pulse, N·m.
    pulse_u: Vec<f64>,
    minv_k: SMatrix<f64, DOF, DOF>,
    minv_c: SMatrix<f64, DOF, DOF>,
    minv_e: SVector<f64, DOF>,
    state: MfuState,
}

/// The model could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MfuBuildError {
    /// Discretisation failed.
    #[error("cannot discretise the MFU model: {0}")]
    Discretise(#[from] DiscretiseError),
}

impl MfuModel {
    /// Discretises a validated profile for ticks of `dt_ns`. Allocates here, never in `step`.
    pub fn new(profile: &MfuProfile, dt_ns: u64) -> Result<Self, MfuBuildError> {
        let (m, c, k, e) = profile.matrices();
        let ss = discrete::second_order_to_state_space(&m, &c, &k, &e)?;
        let dt = dt_s(dt_ns);
        let phi = discrete::transition(&ss.a, dt)?;
        let launch = profile.launch.clone();
        let g = discrete::pulse_input_integrals(&ss, dt, launch.duration_s, &|t| launch.at(t))?;
        let pulse_u = (0..g.len()).map(|j| launch.at(j as f64 * dt)).collect();
        let minv = m.try_inverse().ok_or(DiscretiseError::SingularMass)?;
        Ok(Self {
            profile: profile.clone(),
            dt_ns,
            phi: SMatrix::from_iterator(phi.iter().copied()),
            pulse_g: g
                .iter()
                .map(|v| SVector::from_iterator(v.iter().copied()))
                .collect(),
            pulse_u,
            minv_k: SMatrix::from_iterator((&minv * &k).iter().copied()),
            minv_c: SMatrix::from_iterator((&minv * &c).iter().copied()),
            minv_e: SVector::from_iterator((&minv * &e).iter().copied()),
            state: MfuState::default(),
        })
    }

    /// The continuous state space (for reference integrations and analysis).
    pub fn state_space(&self) -> Result<StateSpace, DiscretiseError> {
        let (m, c, k, e) = self.profile.matrices();
        discrete::second_order_to_state_space(&m, &c, &k, &e)
    }

    /// The profile it was built from.
    pub fn profile(&self) -> &MfuProfile {
        &self.profile
    }

    /// Ticks the pulse lasts.
    pub fn pulse_ticks(&self) -> usize {
        self.pulse_g.len()
    }

    /// Generalised coordinates q and velocities q' of the current state.
    pub fn coordinates(&self) -> ([f64; DOF], [f64; DOF]) {
        let x = &self.state.x;
        let mut q = [0.0; DOF];
        let mut qd = [0.0; DOF];
        q.copy_from_slice(&x[..DOF]);
        qd.copy_from_slice(&x[DOF..]);
        (q, qd)
    }

    /// The launch force acting at the current tick, N·m, and whether any pulse acts.
    fn launch_force(&self) -> (f64, bool) {
        let mut u = 0.0;
        let mut acting = false;
        for &j in self.state.pulse_ticks.iter().filter(|&&j| j != INACTIVE) {
            u += self.pulse_u[j as usize];
            acting = true;
        }
        (u, acting)
    }

    /// Generalised accelerations at the current state and force `u`.
    fn accelerations(&self, u: f64) -> SVector<f64, DOF> {
        let x = SVector::<f64, N>::from_column_slice(&self.state.x);
        let q = x.fixed_rows::<DOF>(0);
        let qd = x.fixed_rows::<DOF>(DOF);
        self.minv_e * u - self.minv_c * qd - self.minv_k * q
    }
}

impl Model for MfuModel {
    type State = MfuState;

    fn name(&self) -> &'static str {
        "mfu"
    }

    fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    fn step(&mut self, out: &mut ModelOutput) {
        let (u, acting) = self.launch_force();
        let qdd = self.accelerations(u);
        let x = &self.state.x;
        out.truck = BodyKinematics::from_heave_pitch(
            [x[2], x[DOF + 2], qdd[2]],
            [x[3], x[DOF + 3], qdd[3]],
        );
        out.launcher = BodyKinematics::from_heave_pitch(
            [x[2], x[DOF + 2], qdd[2]],
            [x[4], x[DOF + 4], qdd[4]],
        );
        out.shot_index = self.state.shots;
        out.firing_phase = u32::from(acting);

        let mut next = self.phi * SVector::<f64, N>::from_column_slice(x);
        for slot in self
            .state
            .pulse_ticks
            .iter_mut()
            .filter(|j| **j != INACTIVE)
        {
            next += self.pulse_g[*slot as usize];
            *slot += 1;
            if *slot as usize >= self.pulse_g.len() {
                *slot = INACTIVE;
            }
        }
        self.state.x.copy_from_slice(next.as_slice());
    }

    fn fire(&mut self) -> Result<(), ModelRefusal> {
        match self.state.pulse_ticks.iter_mut().find(|j| **j == INACTIVE) {
            Some(slot) => {
                *slot = 0;
                self.state.shots += 1;
                Ok(())
            }
            None => Err(ModelRefusal::TooManyActiveLaunches {
                capacity: MAX_ACTIVE_PULSES as u32,
            }),
        }
    }

    /// A single missile launch has no program to stop: its pulse, once
    /// started, runs out (the missile has left the tube).
    fn abort(&mut self) {}

    fn reset(&mut self) {
        self.state = MfuState::default();
    }

    fn state(&self) -> MfuState {
        self.state
    }

    fn restore(&mut self, state: &MfuState) {
        self.state = *state;
        for j in &mut self.state.pulse_ticks {
            if *j != INACTIVE && *j as usize >= self.pulse_g.len() {
                *j = INACTIVE;
            }
        }
    }

    fn state_is_finite(&self) -> bool {
        self.state.x.iter().all(|v| v.is_finite())
    }

    fn linearised(&self) -> LinearisedModel {
        let (m, c, k, _) = self.profile.matrices();
        LinearisedModel {
            coordinates: vec![
                "q1 front unsprung [m]".into(),
                "q2 rear unsprung [m]".into(),
                "q3 body heave [m]".into(),
                "phi1 body pitch [rad]".into(),
                "phi2 launcher angle [rad]".into(),
            ],
            mass: m,
            damping: c,
            stiffness: k,
        }
    }
}

impl MfuModel {
    /// q, q' and q'' (generalised coordinates, velocities, accelerations) at
    /// the current tick, with the launch force now acting.
    pub fn generalised(&self) -> ([f64; DOF], [f64; DOF], [f64; DOF]) {
        let (u, _) = self.launch_force();
        let (q, qd) = self.coordinates();
        let mut qdd = [0.0; DOF];
        qdd.copy_from_slice(self.accelerations(u).as_slice());
        (q, qd, qdd)
    }
}

/// Failure to calibrate.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CalibrationError {
    /// The model could not be built.
    #[error(transparent)]
    Build(#[from] MfuBuildError),
    /// The target is zero or not finite, or the response to the pulse is nil.
    #[error("cannot calibrate to {0} rad: the launcher angle does not respond")]
    NoResponse(f64),
}

/// The pulse amplitude (N·m) for which the launcher angle φ2's dominant
/// excursion after one launch reaches `target_phi2_rad` (seed 002 Fig. 5:
/// −0.065 rad at α0 = 30°), sampled at ticks of `dt_ns`, keeping the profile's
/// shape and duration. The model is linear, so the response to a unit pulse
/// scales: the amplitude is the target over the unit response's excursion.
pub fn calibrate_amplitude(
    profile: &MfuProfile,
    target_phi2_rad: f64,
    dt_ns: u64,
) -> Result<f64, CalibrationError> {
    let mut unit = profile.clone();
    unit.launch.amplitude_n_m = 1.0;
    let mut m = MfuModel::new(&unit, dt_ns)?;
    let _ = m.fire();
    let mut out = ModelOutput::default();
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    let ticks = (3_000_000_000 / dt_ns).max(1);
    for _ in 0..ticks {
        m.step(&mut out);
        lo = lo.min(m.state.x[4]);
        hi = hi.max(m.state.x[4]);
    }
    let dominant = if hi >= -lo { hi } else { lo };
    if !target_phi2_rad.is_finite() || target_phi2_rad == 0.0 || dominant == 0.0 {
        return Err(CalibrationError::NoResponse(target_phi2_rad));
    }
    Ok(target_phi2_rad / dominant)
}
