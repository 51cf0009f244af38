//! The messages of the live view, built from one frame (or one impact):
//! frame transforms, the platform as lines, the time-series sample as JSON.

use foxglove::messages::{
    Color, FrameTransform, FrameTransforms, LinePrimitive, Point3, Pose, Quaternion, SceneEntity,
    SceneUpdate, SpherePrimitive, Timestamp, Vector3, line_primitive,
};
use rt_core::frame::{BodyKinematics, MotionFrame};

use crate::foxglove_view::PlatformShape;

pub(crate) fn stamp(wall_time_ns: i64) -> Timestamp {
    let ns = wall_time_ns.max(0) as u64;
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn v3(a: [f64; 3]) -> Vector3 {
    Vector3 {
        x: a[0],
        y: a[1],
        z: a[2],
    }
}

fn q(a: [f64; 4]) -> Quaternion {
    Quaternion {
        x: a[0],
        y: a[1],
        z: a[2],
        w: a[3],
    }
}

fn p3(a: [f64; 3]) -> Point3 {
    Point3 {
        x: a[0],
        y: a[1],
        z: a[2],
    }
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// Vehicle → truck body, vehicle → launcher, platform base → platform.
pub(crate) fn transforms(f: &MotionFrame, prefix: &str, with_platform: bool) -> FrameTransforms {
    let t = stamp(f.wall_time_ns);
    let tf = |parent: &str, child: &str, pos: [f64; 3], rot: [f64; 4]| FrameTransform {
        timestamp: Some(t),
        parent_frame_id: format!("{prefix}{parent}"),
        child_frame_id: format!("{prefix}{child}"),
        translation: Some(v3(pos)),
        rotation: Some(q(rot)),
    };
    let body =
        |b: &BodyKinematics, child: &str| tf("vehicle", child, b.position_m, b.orientation_xyzw);
    let mut transforms = vec![body(&f.truck, "truck_body"), body(&f.launcher, "launcher")];
    if with_platform {
        let p = &f.platform;
        transforms.push(tf(
            "platform_base",
            "platform",
            p.position_m,
            p.orientation_xyzw,
        ));
    }
    FrameTransforms { transforms }
}

/// The top joints in the base frame for the frame's platform pose.
pub(crate) fn top_joints(shape: &PlatformShape, f: &MotionFrame) -> [[f64; 3]; 6] {
    let p = f.platform.position_m;
    shape.top_m.map(|t| {
        let r = bridges::ros::rotate(f.platform.orientation_xyzw, t);
        [p[0] + r[0], p[1] + r[1], p[2] + r[2]]
    })
}

/// Share of the stroke in use, 0 (shortest) to 1 (longest).
pub(crate) fn stroke_used(shape: &PlatformShape, length_m: f64) -> f64 {
    ((length_m - shape.min_length_m) / (shape.max_length_m - shape.min_length_m)).clamp(0.0, 1.0)
}

/// The platform in its base frame: the base and top joint rings, and the six
/// actuators from green (mid-stroke) to red (at an end of the stroke).
pub(crate) fn platform_scene(shape: &PlatformShape, f: &MotionFrame, prefix: &str) -> SceneUpdate {
    let top = top_joints(shape, f);
    let ring = |points: &[[f64; 3]; 6], color: Color| LinePrimitive {
        r#type: line_primitive::Type::LineLoop as i32,
        pose: None,
        thickness: 0.02,
        scale_invariant: false,
        points: points.iter().copied().map(p3).collect(),
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    };
    let mut legs = LinePrimitive {
        r#type: line_primitive::Type::LineList as i32,
        pose: None,
        thickness: 0.04,
        scale_invariant: false,
        points: Vec::with_capacity(12),
        color: None,
        colors: Vec::with_capacity(12),
        indices: Vec::new(),
    };
    for ((base, top), &length) in shape
        .base_m
        .iter()
        .zip(&top)
        .zip(&f.platform.actuator_length_m)
    {
        let s = stroke_used(shape, length);
        let end = (2.0 * s - 1.0).abs();
        let c = rgba(end, 1.0 - end, 0.1, 1.0);
        legs.points.push(p3(*base));
        legs.points.push(p3(*top));
        legs.colors.push(c);
        legs.colors.push(c);
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(stamp(f.wall_time_ns)),
            frame_id: format!("{prefix}platform_base"),
            id: "platform".into(),
            lifetime: None,
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: vec![
                ring(&shape.base_m, rgba(0.5, 0.5, 0.5, 1.0)),
                ring(&top, rgba(0.2, 0.4, 0.9, 1.0)),
                legs,
            ],
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }],
    }
}

/// The impacts so far as points on the range/deviation plane (REP-103: x
/// along the aim, y left, so a deviation to the right is −y), the aim as a
/// line from the launcher.
pub(crate) fn impact_scene(impacts: &[(f64, f64)], wall_time_ns: i64, prefix: &str) -> SceneUpdate {
    let far = impacts.iter().map(|i| i.0).fold(0.0_f64, f64::max) * 1.1;
    let sphere = |&(range, dev): &(f64, f64)| SpherePrimitive {
        pose: Some(Pose {
            position: Some(v3([range, -dev, 0.0])),
            orientation: Some(q([0.0, 0.0, 0.0, 1.0])),
        }),
        size: Some(v3([far.max(100.0) / 100.0; 3])),
        color: Some(rgba(0.95, 0.3, 0.1, 0.9)),
    };
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(stamp(wall_time_ns)),
            frame_id: format!("{prefix}range"),
            id: "impacts".into(),
            lifetime: None,
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: impacts.iter().map(sphere).collect(),
            cylinders: Vec::new(),
            lines: vec![LinePrimitive {
                r#type: line_primitive::Type::LineStrip as i32,
                pose: None,
                thickness: 0.0,
                scale_invariant: true,
                points: vec![p3([0.0; 3]), p3([far, 0.0, 0.0])],
                color: Some(rgba(0.8, 0.8, 0.8, 1.0)),
                colors: Vec::new(),
                indices: Vec::new(),
            }],
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }],
    }
}

fn body_json(b: &BodyKinematics) -> serde_json::Value {
    serde_json::json!({
        "position_m": b.position_m,
        "orientation_xyzw": b.orientation_xyzw,
        "velocity_m_per_s": b.velocity_m_per_s,
        "angular_velocity_rad_per_s": b.angular_velocity_rad_per_s,
        "acceleration_m_per_s2": b.acceleration_m_per_s2,
        "angular_acceleration_rad_per_s2": b.angular_acceleration_rad_per_s2,
        "specific_force_m_per_s2": b.specific_force_m_per_s2,
    })
}

/// One time-series sample: every value of the frame (field names as in
/// `launchsim_msgs/msg/MotionFrame`), plus each actuator's share of its
/// stroke. serde_json writes the shortest text that reads back as the same
/// f64, so a client gets the frame's values exactly.
pub(crate) fn motion_json(f: &MotionFrame, shape: Option<&PlatformShape>) -> Vec<u8> {
    let p = &f.platform;
    let stroke: Vec<f64> = match shape {
        Some(s) => p
            .actuator_length_m
            .iter()
            .map(|&l| stroke_used(s, l))
            .collect(),
        None => Vec::new(),
    };
    let v = serde_json::json!({
        "tick": f.tick,
        "sim_time_ns": f.sim_time_ns,
        "wall_time_ns": f.wall_time_ns,
        "flags": f.flags,
        "shot_index": f.shot_index,
        "firing_phase": f.firing_phase,
        "truck": body_json(&f.truck),
        "launcher": body_json(&f.launcher),
        "platform": {
            "position_m": p.position_m,
            "orientation_xyzw": p.orientation_xyzw,
            "rpy_rad": p.rpy_rad,
            "velocity_m_per_s": p.velocity_m_per_s,
            "rpy_rate_rad_per_s": p.rpy_rate_rad_per_s,
            "acceleration_m_per_s2": p.acceleration_m_per_s2,
            "rpy_acceleration_rad_per_s2": p.rpy_acceleration_rad_per_s2,
            "actuator_length_m": p.actuator_length_m,
            "stroke_used": stroke,
            "state": p.state,
            "limits": p.limits,
        },
    });
    serde_json::to_vec(&v).unwrap_or_default()
}

/// JSON Schema of [`motion_json`] (Foxglove offers its paths in plots).
pub(crate) fn motion_schema() -> Vec<u8> {
    let num = serde_json::json!({"type": "number"});
    let vec = |n: usize| serde_json::json!({"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n});
    let body = serde_json::json!({
        "type": "object",
        "properties": {
            "position_m": vec(3), "orientation_xyzw": vec(4), "velocity_m_per_s": vec(3),
            "angular_velocity_rad_per_s": vec(3), "acceleration_m_per_s2": vec(3),
            "angular_acceleration_rad_per_s2": vec(3), "specific_force_m_per_s2": vec(3),
        }
    });
    let schema = serde_json::json!({
        "type": "object",
        "properties": {
            "tick": num, "sim_time_ns": num, "wall_time_ns": num, "flags": num,
            "shot_index": num, "firing_phase": num,
            "truck": body, "launcher": body,
            "platform": {
                "type": "object",
                "properties": {
                    "position_m": vec(3), "orientation_xyzw": vec(4), "rpy_rad": vec(3),
                    "velocity_m_per_s": vec(3), "rpy_rate_rad_per_s": vec(3),
                    "acceleration_m_per_s2": vec(3), "rpy_acceleration_rad_per_s2": vec(3),
                    "actuator_length_m": vec(6), "stroke_used": {"type": "array", "items": num},
                    "state": num, "limits": num,
                }
            },
        }
    });
    serde_json::to_vec(&schema).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape() -> PlatformShape {
        let ring = |r: f64, z: f64| {
            let mut out = [[0.0; 3]; 6];
            for (k, o) in out.iter_mut().enumerate() {
                let a = k as f64 * std::f64::consts::PI / 3.0;
                *o = [r * a.cos(), r * a.sin(), z];
            }
            out
        };
        PlatformShape {
            base_m: ring(1.0, 0.0),
            top_m: ring(0.6, 0.0),
            min_length_m: 0.8,
            max_length_m: 1.2,
        }
    }

    #[test]
    fn the_top_ring_follows_the_platform_pose() {
        let mut f = MotionFrame::default();
        f.platform.position_m = [0.1, 0.0, 1.0];
        // 90° about z.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        f.platform.orientation_xyzw = [0.0, 0.0, h, h];
        let top = top_joints(&shape(), &f);
        // Joint 0 at (0.6, 0, 0) turns to (0, 0.6, 0), then moves.
        assert!((top[0][0] - 0.1).abs() < 1e-12 && (top[0][1] - 0.6).abs() < 1e-12);
        assert!((top[0][2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn actuators_are_green_mid_stroke_and_red_at_its_ends() {
        let mut f = MotionFrame::default();
        f.platform.actuator_length_m = [1.0, 0.8, 1.2, 0.5, 2.0, 1.1];
        let s = platform_scene(&shape(), &f, "p_");
        let legs = &s.entities[0].lines[2];
        assert_eq!(legs.points.len(), 12);
        let (mid, low, high) = (&legs.colors[0], &legs.colors[2], &legs.colors[4]);
        assert!(mid.g > 0.99 && mid.r < 0.01, "{mid:?}");
        assert!(low.r > 0.99 && high.r > 0.99, "{low:?} {high:?}");
        // Beyond the stroke (impossible past the gate) clamps, no NaN.
        assert!(
            legs.colors
                .iter()
                .all(|c| c.r.is_finite() && c.g.is_finite())
        );
        assert_eq!(s.entities[0].frame_id, "p_platform_base");
    }

    #[test]
    fn the_json_sample_carries_every_value_exactly() {
        let mut f = MotionFrame {
            tick: 42,
            ..MotionFrame::default()
        };
        f.truck.acceleration_m_per_s2 = [0.1, -1.0 / 3.0, std::f64::consts::PI];
        let v: serde_json::Value = serde_json::from_slice(&motion_json(&f, None)).expect("json");
        assert_eq!(v["tick"], 42);
        let a = &v["truck"]["acceleration_m_per_s2"];
        for (i, want) in f.truck.acceleration_m_per_s2.iter().enumerate() {
            assert_eq!(a[i].as_f64().map(f64::to_bits), Some(want.to_bits()));
        }
        let schema: serde_json::Value = serde_json::from_slice(&motion_schema()).expect("schema");
        assert_eq!(
            schema["properties"]["truck"]["properties"]["acceleration_m_per_s2"]["maxItems"],
            3
        );
    }
}
