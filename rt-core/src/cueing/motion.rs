//! The vehicle's motion at the cueing point (truck, launcher or a blend,
//! the lever arm included).

use super::config::PlatformConfig;
use crate::frame::BodyKinematics;

/// Specific force and angular acceleration at a point `r` (body frame) of
/// a rigid body: `f + α×r + ω×(ω×r)`.
fn at_point(b: &BodyKinematics, r: &[f64; 3]) -> ([f64; 3], [f64; 3]) {
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let w = b.angular_velocity_rad_per_s;
    let al = b.angular_acceleration_rad_per_s2;
    let t = cross(al, *r);
    let c = cross(w, cross(w, *r));
    let f = b.specific_force_m_per_s2;
    (
        [f[0] + t[0] + c[0], f[1] + t[1] + c[1], f[2] + t[2] + c[2]],
        al,
    )
}

/// What the cueing stage takes from the vehicle: the motion at the cueing
/// point, blended between the bodies by `launcher_weight`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VehicleMotion {
    /// Specific force at the cueing point, body frame, m/s² ((0, 0, g) at rest).
    pub specific_force: [f64; 3],
    /// Angular velocity, body frame, rad/s.
    pub angular_velocity: [f64; 3],
    /// Angular acceleration, body frame, rad/s².
    pub angular_acceleration: [f64; 3],
}

/// The vehicle motion the platform `cfg` cues, from the two bodies.
pub fn vehicle_motion(
    cfg: &PlatformConfig,
    truck: &BodyKinematics,
    launcher: &BodyKinematics,
) -> VehicleMotion {
    let (ft, at) = at_point(truck, &cfg.point_from_truck_m);
    let (fl, al) = at_point(launcher, &cfg.point_from_launcher_m);
    let w = cfg.launcher_weight;
    let mut m = VehicleMotion::default();
    for i in 0..3 {
        m.specific_force[i] = (1.0 - w) * ft[i] + w * fl[i];
        m.angular_acceleration[i] = (1.0 - w) * at[i] + w * al[i];
        m.angular_velocity[i] = (1.0 - w) * truck.angular_velocity_rad_per_s[i]
            + w * launcher.angular_velocity_rad_per_s[i];
    }
    m
}
