//! Stewart-platform geometry: inverse kinematics (pose → six actuator
//! lengths, closed form), numerical forward kinematics (lengths → pose,
//! Newton on the inverse), and the Jacobian used to reject singular
//! geometries at load.
//!
//! Frames: the base frame is fixed to the floor, z up, origin at the centre
//! of the base joint circle; the platform frame is fixed to the moving top,
//! origin at the centre of the top joint circle. At the neutral pose the
//! platform frame is the base frame raised by `neutral_height_m`. A pose is
//! `[x, y, z, roll, pitch, yaw]`: the platform origin's displacement from
//! neutral (m) and ZYX Euler angles (rad), `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.

/// Pose `[x, y, z, roll, pitch, yaw]` relative to neutral (m, rad).
pub type Pose = [f64; 6];

/// Joint coordinates of a six-actuator Stewart platform.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    /// Base joint centres in the base frame, m.
    pub base_m: [[f64; 3]; 6],
    /// Top joint centres in the platform frame, m.
    pub top_m: [[f64; 3]; 6],
    /// Height of the platform origin above the base origin at neutral, m.
    pub neutral_height_m: f64,
}

/// `Rz(yaw)·Ry(pitch)·Rx(roll)` as rows.
#[inline]
pub fn rotation(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The specific force a body with ZYX attitude (roll, pitch, yaw) and
/// acceleration `a` (vertical-up frame, m/s²) feels, in its own axes:
/// `Rᵀ (a + g ẑ)` with standard gravity.
#[inline]
pub fn specific_force(roll: f64, pitch: f64, yaw: f64, a: [f64; 3]) -> [f64; 3] {
    let r = rotation(roll, pitch, yaw);
    let v = [a[0], a[1], a[2] + crate::frame::STANDARD_GRAVITY_M_PER_S2];
    std::array::from_fn(|j| r[0][j] * v[0] + r[1][j] * v[1] + r[2][j] * v[2])
}

/// The unit quaternion (x, y, z, w) of `Rz(yaw)·Ry(pitch)·Rx(roll)`.
#[inline]
pub fn quaternion(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
}

impl Geometry {
    /// Actuator lengths (joint centre to joint centre) at `pose`, m.
    /// Closed form, no allocation.
    #[inline]
    pub fn lengths(&self, pose: &Pose) -> [f64; 6] {
        let r = rotation(pose[3], pose[4], pose[5]);
        let o = [pose[0], pose[1], pose[2] + self.neutral_height_m];
        let mut l = [0.0; 6];
        for (i, li) in l.iter_mut().enumerate() {
            let t = self.top_m[i];
            let b = self.base_m[i];
            let mut s = 0.0;
            for (k, rk) in r.iter().enumerate() {
                let d = o[k] + rk[0] * t[0] + rk[1] * t[1] + rk[2] * t[2] - b[k];
                s += d * d;
            }
            *li = s.sqrt();
        }
        l
    }

    /// `∂l_i/∂pose_j` at `pose` by central differences (load-time use).
    pub fn jacobian(&self, pose: &Pose) -> [[f64; 6]; 6] {
        let h = 1e-6;
        let mut jac = [[0.0; 6]; 6];
        for j in 0..6 {
            let mut p = *pose;
            p[j] += h;
            let lp = self.lengths(&p);
            p[j] -= 2.0 * h;
            let lm = self.lengths(&p);
            for i in 0..6 {
                jac[i][j] = (lp[i] - lm[i]) / (2.0 * h);
            }
        }
        jac
    }

    /// Forward kinematics: the pose whose actuator lengths are `lengths`,
    /// found by Newton's method on [`Geometry::lengths`] from `guess`.
    /// `None` when it does not converge to 1e-12 m within 50 iterations
    /// (unreachable lengths, or a singular configuration on the way).
    pub fn forward(&self, lengths: &[f64; 6], guess: &Pose) -> Option<Pose> {
        let mut pose = *guess;
        for _ in 0..50 {
            let l = self.lengths(&pose);
            let r: Vec<f64> = (0..6).map(|i| l[i] - lengths[i]).collect();
            if r.iter().all(|e| e.abs() < 1e-12) {
                return Some(pose);
            }
            let jac = self.jacobian(&pose);
            let jm = nalgebra::DMatrix::from_fn(6, 6, |i, j| jac[i][j]);
            let step = jm.lu().solve(&nalgebra::DVector::from_vec(r))?;
            for (p, s) in pose.iter_mut().zip(step.iter()) {
                *p -= s;
            }
            if !pose.iter().all(|v| v.is_finite()) {
                return None;
            }
        }
        let l = self.lengths(&pose);
        (0..6)
            .all(|i| (l[i] - lengths[i]).abs() < 1e-12)
            .then_some(pose)
    }

    /// Smallest singular value of the Jacobian at `pose` (m per unit of
    /// pose): near zero the platform loses stiffness in some direction.
    pub fn smallest_singular_value(&self, pose: &Pose) -> f64 {
        let jac = self.jacobian(pose);
        let jm = nalgebra::DMatrix::from_fn(6, 6, |i, j| jac[i][j]);
        // Bounded (NaN when not finite or not converged): the loader runs it.
        crate::modal::singular_values(&jm).map_or(f64::NAN, |s| {
            s.iter().cloned().fold(f64::INFINITY, f64::min)
        })
    }

    /// A symmetric hexapod: base joints in pairs on a circle of radius
    /// `base_radius`, pair centres 120° apart at 0°, 120°, 240°, joints of a
    /// pair `base_pair_angle` apart; top joints likewise on `top_radius`,
    /// the pattern rotated by 60°. Actuator i joins base joint i to the
    /// nearest top joint of the neighbouring top pair (the usual 6-6 layout).
    pub fn symmetric(
        base_radius: f64,
        top_radius: f64,
        base_pair_angle: f64,
        top_pair_angle: f64,
        neutral_height_m: f64,
    ) -> Self {
        use std::f64::consts::PI;
        let mut base_m = [[0.0; 3]; 6];
        let mut top_m = [[0.0; 3]; 6];
        for k in 0..3 {
            let c = 2.0 * PI * k as f64 / 3.0;
            // Base pair around c; each joins the top joint across the gap
            // towards the neighbouring top pair centre (c ± 60°).
            for (s, side) in [(-1.0, 0), (1.0, 1)] {
                let i = 2 * k + side;
                let ab = c + s * 0.5 * base_pair_angle;
                let at = c + s * (PI / 3.0 - 0.5 * top_pair_angle);
                base_m[i] = [base_radius * ab.cos(), base_radius * ab.sin(), 0.0];
                top_m[i] = [top_radius * at.cos(), top_radius * at.sin(), 0.0];
            }
        }
        Self {
            base_m,
            top_m,
            neutral_height_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hexapod() -> Geometry {
        Geometry::symmetric(0.747, 0.5623, 0.316, 0.178, 0.6607)
    }

    #[test]
    fn neutral_lengths_are_equal_by_symmetry() {
        let l = hexapod().lengths(&[0.0; 6]);
        for li in l {
            assert!((li - l[0]).abs() < 1e-12);
        }
        // flightsim-motion's mid-stroke length 0.85163 m at this height.
        assert!((l[0] - 0.85163).abs() < 2e-4, "{}", l[0]);
    }

    #[test]
    fn quaternion_matches_rotation_matrix() {
        let (r, p, y) = (0.2, -0.3, 0.4);
        let m = rotation(r, p, y);
        let [qx, qy, qz, qw] = quaternion(r, p, y);
        let q = [
            [
                1.0 - 2.0 * (qy * qy + qz * qz),
                2.0 * (qx * qy - qz * qw),
                2.0 * (qx * qz + qy * qw),
            ],
            [
                2.0 * (qx * qy + qz * qw),
                1.0 - 2.0 * (qx * qx + qz * qz),
                2.0 * (qy * qz - qx * qw),
            ],
            [
                2.0 * (qx * qz - qy * qw),
                2.0 * (qy * qz + qx * qw),
                1.0 - 2.0 * (qx * qx + qy * qy),
            ],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[i][j] - q[i][j]).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn forward_kinematics_inverts_inverse_kinematics_across_the_workspace() {
        let g = hexapod();
        // A deterministic grid-like sweep over a workspace box.
        let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let span = [0.12, 0.12, 0.1, 0.15, 0.15, 0.2];
        let mut worst: f64 = 0.0;
        for _ in 0..2000 {
            let mut pose = [0.0; 6];
            for (p, s) in pose.iter_mut().zip(span) {
                *p = s * next();
            }
            let l = g.lengths(&pose);
            let back = g.forward(&l, &[0.0; 6]).expect("converges");
            for i in 0..3 {
                worst = worst.max((back[i] - pose[i]).abs());
            }
            // Joint positions agree to 1e-9 m: angles scaled by the top radius.
            for i in 3..6 {
                worst = worst.max((back[i] - pose[i]).abs() * 0.5623);
            }
        }
        assert!(worst < 1e-9, "worst round-trip error {worst:e}");
    }

    #[test]
    fn flat_geometry_is_singular() {
        // All joints on one circle, top in the base plane: no heave stiffness.
        let g = Geometry::symmetric(0.7, 0.7, 0.3, 0.3, 0.0);
        assert!(g.smallest_singular_value(&[0.0; 6]) < 1e-6);
        assert!(hexapod().smallest_singular_value(&[0.0; 6]) > 0.05);
    }
}
