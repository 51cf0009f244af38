"""Reads a launchsim recording with the official readers (mcap,
mcap-ros2-support), decodes every message, and checks the ROS 2 messages
against the raw MotionFrame of the same stamp. Writes a JSON summary and the
frames as hex lines (for the Rust side's bit-exact comparison).

    mcap_check.py FILE SUMMARY_JSON FRAMES_HEX
"""
import ctypes
import json
import struct
import sys
from collections import Counter

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

import launchsim_types as t

path, out_json, out_hex = sys.argv[1:4]
summary = {"counts": Counter(), "mismatches": [], "events": [], "diagnostics": 0}
frames = {}
msgs = []
with open(path, "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    header = reader.get_header()
    s = reader.get_summary()
    summary["profile"] = header.profile
    summary["channels"] = {c.topic: [c.message_encoding, s.schemas[c.schema_id].name if c.schema_id else ""]
                           for c in s.channels.values()}
    summary["schema_encodings"] = sorted({sc.encoding for sc in s.schemas.values()})
    summary["chunk_compression"] = sorted({ci.compression for ci in s.chunk_indexes})
    summary["metadata"] = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    summary["attachments"] = {a.name: bytes(a.data).decode() for a in reader.iter_attachments()}
    # Raw frames first, then everything else. The frame channel is a CDR
    # launchsim_msgs/msg/MotionFrame whose body is the frame's memory: decoded
    # here by mcap-ros2-support from the recorded schema, and every field
    # compared with the ctypes twin read from the bytes after the header.
    # (Recordings made before that schema carried the raw frame, schemaless.)
    f.seek(0)
    frame_topics = [c.topic for c in s.channels.values() if c.topic.endswith("/motion_frame")]
    summary["channels_without_qos"] = sorted(c.topic for c in s.channels.values()
                                             if not c.metadata.get("offered_qos_profiles"))

    def fields(obj, ctype):
        """(name, value) pairs of a decoded message in the ctypes twin's field order."""
        out = []
        for name, ty in ctype._fields_:
            v = getattr(obj, name)
            if hasattr(ty, "_fields_"):
                out += [(f"{name}.{n}", x) for n, x in fields(v, ty)]
            elif hasattr(ty, "_length_"):
                out += [(f"{name}[{i}]", x) for i, x in enumerate(v)]
            else:
                out.append((name, v))
        return out

    for _, channel, message in reader.iter_messages(topics=frame_topics):
        cdr = channel.message_encoding == "cdr"
        fr = t.MotionFrame.from_buffer_copy(message.data[4:] if cdr else message.data)
        frames[fr.wall_time_ns] = fr
        summary["counts"][channel.topic] += 1
    if any(c.message_encoding == "cdr" for c in s.channels.values() if c.topic in frame_topics):
        checked = 0
        for _, channel, message, m in reader.iter_decoded_messages(topics=frame_topics):
            fr = frames.get(m.wall_time_ns)
            want = fields(fr, t.MotionFrame) if fr is not None else None
            got = fields(m, t.MotionFrame)
            if want is None or [(n, repr(v)) for n, v in got] != [(n, repr(v)) for n, v in want]:
                summary["mismatches"].append(f"{channel.topic} at {m.wall_time_ns}: decoded frame differs")
            checked += 1
        summary["frames_decoded"] = checked
    ros_topics = [c.topic for c in s.channels.values() if c.message_encoding == "cdr" and c.topic not in frame_topics]
    for _, channel, message, m in reader.iter_decoded_messages(topics=ros_topics):
        topic = channel.topic
        summary["counts"][topic] += 1
        if topic.endswith("/events"):
            summary["events"].append({"seq": m.seq, "kind": m.kind, "tick": m.tick, "sim_time_ns": m.sim_time_ns,
                                      "command_kind": m.command_kind, "request_id": m.request_id,
                                      "sender": m.sender, "text": m.text})
            if m.kind in (t.EVENT_ROUND_EXIT, t.EVENT_ROUND_IMPACT):
                # Round events as "round KIND SHOT TUBE TICK OFFSET_NS" and the f64
                # bits of elevation, traverse, range, deviation, time of flight,
                # muzzle velocity, peak pressure, time in bore.
                bits = [struct.unpack("<Q", struct.pack("<d", v))[0]
                        for v in (m.elevation_rad, m.traverse_rad, m.range_m, m.deviation_m, m.time_of_flight_s,
                                  m.muzzle_velocity_m_s, m.peak_pressure_pa, m.time_in_bore_s)]
                summary.setdefault("rounds", []).append(
                    " ".join(str(x) for x in ["round", m.kind, m.shot, m.tube, m.tick, m.offset_ns] + bits))
            continue
        if topic == "/diagnostics":
            summary["diagnostics"] += 1
            continue
        if topic.endswith("/platform/actuator_commands"):
            fr = frames.get(message.log_time)
            if fr is None:
                summary["mismatches"].append(f"{topic}: no frame at {message.log_time}")
            elif [x.hex() for x in m.data] != [x.hex() for x in fr.platform.actuator_length_m] \
                    or [d.label for d in m.layout.dim] != ["actuators"]:
                summary["mismatches"].append(f"{topic} at {message.log_time}: {list(m.data)}")
            continue
        stamp = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
        if message.log_time != stamp:
            summary["mismatches"].append(f"{topic}: log time {message.log_time} != stamp {stamp}")
        fr = frames.get(stamp)
        if fr is None:
            summary["mismatches"].append(f"{topic}: no frame at {stamp}")
            continue
        body = fr.truck if "/truck/" in topic else fr.launcher
        pl = fr.platform
        if topic.endswith("/platform/pose_setpoint"):
            got = [m.pose.position.x, m.pose.position.y, m.pose.position.z, m.pose.orientation.x,
                   m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w]
            want = list(pl.position_m) + list(pl.orientation_xyzw)
            summary.setdefault("platform_frames", set()).add(m.header.frame_id)
        elif topic.endswith("/platform/twist_setpoint"):
            got = [m.twist.linear.x, m.twist.linear.y, m.twist.linear.z]
            want = list(pl.velocity_m_per_s)
        elif topic.endswith("/platform/accel_setpoint"):
            got = [m.accel.linear.x, m.accel.linear.y, m.accel.linear.z]
            want = list(pl.acceleration_m_per_s2)
        elif topic.endswith("/imu"):
            got = [m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w,
                   m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                   m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z]
            want = list(body.orientation_xyzw) + list(body.angular_velocity_rad_per_s) + list(body.specific_force_m_per_s2)
        elif topic.endswith("/accel"):
            got = [m.accel.linear.x, m.accel.linear.y, m.accel.linear.z]
            want = list(body.acceleration_m_per_s2)
        else:
            got = [m.twist.linear.x, m.twist.linear.y, m.twist.linear.z]
            want = list(body.velocity_m_per_s)
        if [g.hex() for g in got] != [w.hex() for w in want]:
            summary["mismatches"].append(f"{topic} at {stamp}: {got} != {want}")
with open(out_hex, "w") as h:
    for stamp in sorted(frames):
        fr = frames[stamp]
        h.write(bytes(ctypes.string_at(ctypes.addressof(fr), ctypes.sizeof(fr))).hex() + "\n")
summary["counts"] = dict(summary["counts"])
summary["platform_frames"] = sorted(summary.get("platform_frames", []))
summary["max_platform_heave"] = max((fr.platform.position_m[2] for fr in frames.values()), default=0.0)
summary["min_platform_heave"] = min((fr.platform.position_m[2] for fr in frames.values()), default=0.0)
summary["mismatches"] = summary["mismatches"][:20]
json.dump(summary, open(out_json, "w"), indent=1)
print(f"{sum(summary['counts'].values())} messages, {len(summary['mismatches'])} mismatches")
