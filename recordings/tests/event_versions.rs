//! Events read back as recorded, whichever EventRecord layout the
//! recording was made from: the current message with the exit offset and
//! the in-bore values, and v2's (without them) under the same schema name.

use std::collections::BTreeMap;
use std::path::Path;

use bridges::ros::msgs::{LaunchEvent, LaunchEventV2};
use bridges::ros::schema::{definitions, encode};
use recordings::reader::read_bytes;

/// A recording of one LaunchEvent schema and one message on its topic.
fn events_file(schema: &str, message: &[u8]) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .create(&mut buf)
        .expect("writer");
    let id = w
        .add_schema(
            "launchsim_msgs/msg/LaunchEvent",
            "ros2msg",
            schema.as_bytes(),
        )
        .expect("schema");
    let ch = w
        .add_channel(id, "/launchsim/events", "cdr", &BTreeMap::new())
        .expect("channel");
    let header = mcap::records::MessageHeader {
        channel_id: ch,
        sequence: 1,
        log_time: 1,
        publish_time: 1,
    };
    w.write_to_known_channel(&header, message).expect("message");
    w.finish().expect("finish");
    drop(w);
    buf.into_inner()
}

fn launch_event_schema() -> String {
    definitions()
        .into_iter()
        .find(|(n, _)| *n == "launchsim_msgs/msg/LaunchEvent")
        .expect("LaunchEvent")
        .1
}

fn round_impact() -> LaunchEvent {
    LaunchEvent {
        seq: 3,
        kind: 11,
        tick: 1234,
        shot: 17,
        shots: 1,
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
        text: "round 17".into(),
        ..LaunchEvent::default()
    }
}

#[test]
fn a_round_event_reads_back_with_its_exit_offset_and_in_bore_values() {
    let e = round_impact();
    let bytes = events_file(&launch_event_schema(), &encode(&e).expect("encodes"));
    let r = read_bytes(Path::new("t.mcap"), &bytes).expect("reads");
    assert_eq!(r.damage, None);
    assert_eq!(r.events, [e]);
}

#[test]
fn a_recording_of_event_record_v2_still_reads() {
    // The v2 schema: today's without the exit offset and in-bore fields.
    let new = [
        "uint32 offset_ns",
        "float64 muzzle_velocity_m_s",
        "float64 peak_pressure_pa",
        "float64 time_in_bore_s",
    ];
    let schema: String = launch_event_schema()
        .lines()
        .filter(|l| !new.contains(l))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(schema.contains("float64 time_of_flight_s\n"));
    let e = round_impact();
    let v2 = LaunchEventV2 {
        header: e.header.clone(),
        seq: e.seq,
        kind: e.kind,
        tick: e.tick,
        sim_time_ns: e.sim_time_ns,
        sender: e.sender,
        request_id: e.request_id,
        command_kind: e.command_kind,
        reason: e.reason,
        count: e.count,
        shot: e.shot,
        shots: e.shots,
        tube: e.tube,
        elevation_rad: e.elevation_rad,
        traverse_rad: e.traverse_rad,
        range_m: e.range_m,
        deviation_m: e.deviation_m,
        time_of_flight_s: e.time_of_flight_s,
        text: e.text.clone(),
    };
    let bytes = events_file(&schema, &encode(&v2).expect("encodes"));
    let r = read_bytes(Path::new("t.mcap"), &bytes).expect("reads");
    assert_eq!(r.damage, None);
    // Everything v2 held; the fields it did not hold are 0.
    let want = LaunchEvent {
        offset_ns: 0,
        muzzle_velocity_m_s: 0.0,
        peak_pressure_pa: 0.0,
        time_in_bore_s: 0.0,
        ..e
    };
    assert_eq!(r.events, [want]);
}
