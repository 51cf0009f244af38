//! Motion cueing and platform safety: vehicle motion in, safe 6-DOF
//! platform setpoints out, every tick, without allocation.
//!
//! ```text
//! truck / launcher kinematics ─► motion at the cueing point (blend, lever arm)
//!   specific force ─► scale ─► high-pass (2nd or 3rd order), ∫∫ ─► x y z
//!                   └► scale ─► low-pass ─► tilt (asin, rate-limited) ─┐
//!   angular accel.  ─► scale ─► high-pass (2nd order), ∫∫ ─► roll pitch yaw (+ tilt)
//!                                                      │
//!        state machine (stage.rs): parked / engaging / active / parking / e-stop,
//!        planned moves (plan.rs) for engage and the way down to park
//!                                                      ▼
//!   safety gate (pos/vel/acc/jerk per DOF, strokes, actuator rates, a certified way down)
//!                                                      ▼
//!                        pose, twist, acceleration, six actuator lengths
//! ```
//!
//! Classical washout (Reid & Nahon's classical algorithm in the form used by
//! working motion drivers, `../shared/notes/platforms.md`). The high-pass
//! filters act on accelerations and are integrated twice inside the same
//! linear system ([`filter::Lti`]), so position, velocity and acceleration
//! cues are consistent. A third-order translational high-pass returns the
//! platform to neutral under sustained specific force; the sustained part is
//! rendered by tilt coordination instead, its rate kept below the
//! perception threshold. Onset priority: for `onset_s` after each launch the
//! tilt rate is brought to zero (smoothly, within 0.2 s) and held there, so
//! the launch kick's first peak goes to the
//! platform through the translational channel at its configured scale,
//! without a tilt motion competing for the gate's acceleration and jerk.
//!
//! Small-angle conventions, written down: the cueing point's specific force
//! is taken in the driving body's frame (the platform's own tilt is the tilt
//! channel's business); body angular accelerations drive the Euler-angle
//! channels directly (the vehicle's angles stay below a few degrees).

// Six axes and six actuators indexed together: index loops read clearer.
#![allow(clippy::needless_range_loop)]

mod config;
pub mod filter;
pub mod gate;
pub mod geometry;
pub mod interlock;
mod motion;
pub mod plan;
pub mod show;
mod stage;
pub mod validate;

pub use config::{
    CueingStats, DOF_NAMES, HighPass, PlatformCommand, PlatformConfig, PlatformError,
    PlatformRefusal, PlatformState, Tilt,
};
pub use gate::{
    ActuatorLimits, AxisLimits, AxisState, Drive, Gate, GateReport, StopBounds, Target,
};
pub use geometry::{Geometry, Pose};
pub use interlock::{Interlock, MAX_OUTPUTS, OutputCause, OutputChange, OutputHealth};
pub use motion::{VehicleMotion, vehicle_motion};
pub use stage::{BLEND_S, Cueing, ParkReport, StopCause};
pub use validate::PlatformBounds;
