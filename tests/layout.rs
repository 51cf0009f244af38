//! The C header and the Python ctypes twins of the iceoryx2 records have the
//! Rust types' sizes, alignments and field offsets, and the type names
//! iceoryx2 compares.

mod common;

use std::collections::BTreeMap;
use std::mem::{align_of, offset_of, size_of};
use std::process::Command;

use bridges::status::{MAX_STATUS_PROGRAMS, STATUS_RECORD_VERSION, StatusRecord};
use bridges::wire::{
    COMMAND_RECORD_VERSION, CommandRecord, EVENT_RECORD_VERSION, EVENT_TEXT_LEN, EventRecord,
    MAX_PROGRAM_SHOTS, PROGRAM_NAME_LEN,
};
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
            offset_ns, elevation_rad, traverse_rad, range_m, deviation_m, time_of_flight_s,
            muzzle_velocity_m_s, peak_pressure_pa, time_in_bore_s, reserved, text),
        table!(StatusRecord, "launchsim_status_record_t": version, platform_state,
            wall_time_ns, dt_ns, next_tick, ticks, late, overruns, dropped, sink_overflows,
            event_overflows, rejected_commands, faults, wake_ns, compute_ns, limited_ticks,
            park_bound_ns, estop_bound_ns, program_count, reserved, model, profile, programs),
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
            "launchsim_status_record_t" => "StatusRecord",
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
    for define in [
        format!("#define LAUNCHSIM_COMMAND_RECORD_VERSION {COMMAND_RECORD_VERSION}u\n"),
        format!("#define LAUNCHSIM_EVENT_RECORD_VERSION {EVENT_RECORD_VERSION}u\n"),
        format!("#define LAUNCHSIM_MAX_PROGRAM_SHOTS {MAX_PROGRAM_SHOTS}\n"),
        format!("#define LAUNCHSIM_PROGRAM_NAME_LEN {PROGRAM_NAME_LEN}\n"),
        format!("#define LAUNCHSIM_EVENT_TEXT_LEN {EVENT_TEXT_LEN}\n"),
        format!("#define LAUNCHSIM_STATUS_RECORD_VERSION {STATUS_RECORD_VERSION}u\n"),
        format!("#define LAUNCHSIM_MAX_STATUS_PROGRAMS {MAX_STATUS_PROGRAMS}\n"),
        format!(
            "#define LAUNCHSIM_CMD_SET_ISOLATION {}u\n",
            bridges::wire::command_kind::SET_ISOLATION
        ),
        format!(
            "#define LAUNCHSIM_CMD_OUTPUT {}u ",
            bridges::wire::command_kind::OUTPUT
        ),
        format!(
            "#define LAUNCHSIM_FLAG_DESCENDING (1u << {})",
            rt_core::frame::flags::DESCENDING.trailing_zeros()
        ),
        format!(
            "#define LAUNCHSIM_CMD_HAS_GAINS (1u << {})",
            bridges::wire::command_flags::HAS_GAINS.trailing_zeros()
        ),
    ] {
        assert!(header.contains(&define), "{define:?} in the header");
    }
    // SAFETY: type_name only returns a static string.
    for name in unsafe {
        [
            MotionFrame::type_name(),
            CommandRecord::type_name(),
            EventRecord::type_name(),
            StatusRecord::type_name(),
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
    let twin = common::read(&common::root().join("bridges/python/launchsim_types.py"));
    for line in [
        format!(
            "CMD_SET_ISOLATION = {}\n",
            bridges::wire::command_kind::SET_ISOLATION
        ),
        format!("CMD_OUTPUT = {} ", bridges::wire::command_kind::OUTPUT),
        format!(
            "FLAG_DESCENDING = 1 << {}\n",
            rt_core::frame::flags::DESCENDING.trailing_zeros()
        ),
        format!(
            "CMD_HAS_GAINS = 1 << {}\n",
            bridges::wire::command_flags::HAS_GAINS.trailing_zeros()
        ),
    ] {
        assert!(twin.contains(&line), "{line:?} in the Python twin");
    }
    // SAFETY: type_name only returns a static string.
    for name in unsafe {
        [
            BodyKinematics::type_name(),
            PlatformSetpoint::type_name(),
            MotionFrame::type_name(),
            CommandRecord::type_name(),
            EventRecord::type_name(),
            StatusRecord::type_name(),
        ]
    } {
        assert!(text.contains(&format!("type {name}")), "{name}: {text}");
    }
}

#[test]
fn the_python_twin_decodes_a_round_event_field_by_field() {
    let mut r = EventRecord {
        kind: bridges::wire::event_kind::ROUND_IMPACT,
        seq: 41,
        tick: 1234,
        sim_time_ns: 1_234_000_000,
        wall_time_ns: -7,
        sender: 5,
        request_id: 6,
        command_kind: 1,
        reason: 9,
        count: 11,
        shot: 17,
        shots: 40,
        tube: 3,
        offset_ns: 412_345,
        elevation_rad: 0.71,
        traverse_rad: -0.12,
        range_m: 1520.5,
        deviation_m: -3.25,
        time_of_flight_s: 9.5,
        muzzle_velocity_m_s: 185.5,
        peak_pressure_pa: 2.5e8,
        time_in_bore_s: 0.0021,
        ..EventRecord::default()
    };
    r.set_text("round 17 (tube 3): é");
    // SAFETY: EventRecord is repr(C) plain data without padding (its
    // offsets are checked above); its bytes are all initialised.
    let bytes = unsafe {
        std::slice::from_raw_parts(
            (&r as *const EventRecord).cast::<u8>(),
            size_of::<EventRecord>(),
        )
    };
    let file = common::temp_dir("layout-event").join("event.bin");
    std::fs::write(&file, bytes).expect("write");
    let out = common::python()
        .arg(common::peer("layout.py"))
        .arg("event")
        .arg(&file)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: Vec<(String, String)> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let (k, v) = l.split_once(' ').unwrap_or((l, ""));
            (k.to_string(), v.to_string())
        })
        .collect();
    let f = |v: f64| v.to_bits().to_string();
    let want: Vec<(String, String)> = [
        ("version", r.version.to_string()),
        ("kind", r.kind.to_string()),
        ("seq", r.seq.to_string()),
        ("tick", r.tick.to_string()),
        ("sim_time_ns", r.sim_time_ns.to_string()),
        ("wall_time_ns", r.wall_time_ns.to_string()),
        ("sender", r.sender.to_string()),
        ("request_id", r.request_id.to_string()),
        ("command_kind", r.command_kind.to_string()),
        ("reason", r.reason.to_string()),
        ("count", r.count.to_string()),
        ("shot", r.shot.to_string()),
        ("shots", r.shots.to_string()),
        ("tube", r.tube.to_string()),
        ("offset_ns", r.offset_ns.to_string()),
        ("elevation_rad", f(r.elevation_rad)),
        ("traverse_rad", f(r.traverse_rad)),
        ("range_m", f(r.range_m)),
        ("deviation_m", f(r.deviation_m)),
        ("time_of_flight_s", f(r.time_of_flight_s)),
        ("muzzle_velocity_m_s", f(r.muzzle_velocity_m_s)),
        ("peak_pressure_pa", f(r.peak_pressure_pa)),
        ("time_in_bore_s", f(r.time_in_bore_s)),
        ("reserved", f(0.0)),
        ("text", r.text()),
        ("EVENT_RECORD_VERSION", EVENT_RECORD_VERSION.to_string()),
        ("EVENT_TEXT_LEN", EVENT_TEXT_LEN.to_string()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    assert_eq!(got, want);
}
