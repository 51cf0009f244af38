//! The C header and the Python ctypes twins of the iceoryx2 records have the
//! Rust types' sizes, alignments and field offsets, and the type names
//! iceoryx2 compares.

mod common;

use std::collections::BTreeMap;
use std::mem::{align_of, offset_of, size_of};
use std::process::Command;

use bridges::wire::{CommandRecord, EventRecord};
use iceoryx2::prelude::ZeroCopySend;
use rt_core::frame::{BodyKinematics, MotionFrame, PlatformSetpoint};

macro_rules! table {
    ($t:ident, $cname:literal: $($f:ident),+) => {{
        let mut m = BTreeMap::new();
        m.insert(format!("{} size", stringify!($t)), size_of::<$t>());
        m.insert(format!("{} align", stringify!($t)), align_of::<$t>());
        $(m.insert(format!("{}.{}", stringify!($t), stringify!($f)), offset_of!($t, $f));)+
        (m, $cname, vec![$(stringify!($f)),+])
    }};
}

type Table = (BTreeMap<String, usize>, &'static str, Vec<&'static str>);

fn tables() -> Vec<Table> {
    vec![
        table!(BodyKinematics, "launchsim_body_kinematics_t": position_m, orientation_xyzw,
            velocity_m_per_s, angular_velocity_rad_per_s, acceleration_m_per_s2,
            angular_acceleration_rad_per_s2, specific_force_m_per_s2),
        table!(PlatformSetpoint, "launchsim_platform_setpoint_t": position_m, orientation_xyzw,
            rpy_rad, velocity_m_per_s, rpy_rate_rad_per_s, acceleration_m_per_s2,
            rpy_acceleration_rad_per_s2, actuator_length_m, state, limits),
        table!(MotionFrame, "launchsim_motion_frame_t": version, flags, tick, sim_time_ns,
            wall_time_ns, shot_index, firing_phase, truck, launcher, platform),
        table!(CommandRecord, "launchsim_command_record_t": version, kind, sender, request_id,
            timing, flags, time_ns, elevation_rad, shot_count, reserved, shot_offsets_ns,
            program_name),
        table!(EventRecord, "launchsim_event_record_t": version, kind, seq, tick, sim_time_ns,
            wall_time_ns, sender, request_id, command_kind, reason, count, shot, shots, tube,
            reserved, elevation_rad, traverse_rad, range_m, deviation_m, time_of_flight_s, text),
    ]
}

fn rust_table() -> BTreeMap<String, usize> {
    tables().into_iter().flat_map(|(m, _, _)| m).collect()
}

fn parse(out: &str) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for line in out.lines() {
        let parts: Vec<&str> = line.split_whitespace().collect();
        match parts.as_slice() {
            [name, "size", s, "align", a, "type", _] => {
                m.insert(format!("{name} size"), s.parse().expect("size"));
                m.insert(format!("{name} align"), a.parse().expect("align"));
            }
            [field, off] => {
                m.insert(field.to_string(), off.parse().expect("offset"));
            }
            _ => panic!("unexpected line {line:?}"),
        }
    }
    m
}

#[test]
fn the_c_header_matches_the_rust_layout() {
    let dir = common::temp_dir("layout-c");
    let mut src = String::from(
        "#include <stdio.h>\n#include <stddef.h>\n#include <stdalign.h>\n#include \"launchsim.h\"\nint main(void) {\n",
    );
    for (_, cname, fields) in tables() {
        let rust = match cname {
            "launchsim_body_kinematics_t" => "BodyKinematics",
            "launchsim_platform_setpoint_t" => "PlatformSetpoint",
            "launchsim_motion_frame_t" => "MotionFrame",
            "launchsim_command_record_t" => "CommandRecord",
            _ => "EventRecord",
        };
        src += &format!(
            "printf(\"{rust} size %zu align %zu type -\\n\", sizeof({cname}), alignof({cname}));\n"
        );
        for f in fields {
            src += &format!("printf(\"{rust}.{f} %zu\\n\", offsetof({cname}, {f}));\n");
        }
    }
    src += "return 0;\n}\n";
    let c = dir.join("layout.c");
    std::fs::write(&c, src).expect("write");
    let exe = dir.join("layout");
    let st = Command::new("cc")
        .arg("-std=c11")
        .arg("-Wall")
        .arg("-Werror")
        .arg("-I")
        .arg(common::root().join("bridges/include"))
        .arg(&c)
        .arg("-o")
        .arg(&exe)
        .status()
        .expect("cc runs");
    assert!(st.success(), "the header compiles");
    let out = Command::new(&exe).output().expect("run");
    assert_eq!(parse(&String::from_utf8_lossy(&out.stdout)), rust_table());
    let header = common::read(&common::root().join("bridges/include/launchsim.h"));
    // SAFETY: type_name only returns a static string.
    for name in unsafe {
        [
            MotionFrame::type_name(),
            CommandRecord::type_name(),
            EventRecord::type_name(),
        ]
    } {
        assert!(
            header.contains(&format!("\"{name}\"")),
            "{name} in the header"
        );
    }
}

#[test]
fn the_python_twins_match_the_rust_layout() {
    let out = common::python()
        .arg(common::peer("layout.py"))
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(parse(&text), rust_table());
    // SAFETY: type_name only returns a static string.
    for name in unsafe {
        [
            BodyKinematics::type_name(),
            PlatformSetpoint::type_name(),
            MotionFrame::type_name(),
            CommandRecord::type_name(),
            EventRecord::type_name(),
        ]
    } {
        assert!(text.contains(&format!("type {name}")), "{name}: {text}");
    }
}
