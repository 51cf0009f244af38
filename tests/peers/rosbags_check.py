"""Reads a launchsim recording with rosbags (a third MCAP reader beside mcap
and mcap-ros2-support; its AnyReader is what ROS 2 tool chains built on
rosbags use): the types from the recorded schemas, every message of every
channel decoded, each channel's offered QoS as rosbags parses it. Writes a
JSON summary, and compares every decoded MotionFrame, field by field and bit
for bit, with the frames mcap_check.py wrote as hex (read by mcap, laid out by
the ctypes twin).

    rosbags_check.py FILE SUMMARY_JSON FRAMES_HEX
"""
import json
import struct
import sys
from pathlib import Path

from rosbags.highlevel import AnyReader

import launchsim_types as t

path, out, frames_hex = sys.argv[1:4]
want = {}
for line in open(frames_hex):
    fr = t.MotionFrame.from_buffer_copy(bytes.fromhex(line.strip()))
    want[fr.tick] = fr


def bits(v):
    return struct.unpack("<Q", struct.pack("<d", float(v)))[0]


def flat(obj, ctype, prefix=""):
    """(name, value as bits or int) of a message in the ctypes twin's field order."""
    out = []
    for name, ty in ctype._fields_:
        v = getattr(obj, name)
        if hasattr(ty, "_fields_"):
            out += flat(v, ty, f"{prefix}{name}.")
        elif hasattr(ty, "_length_"):
            out += [(f"{prefix}{name}[{i}]", bits(x)) for i, x in enumerate(v)]
        else:
            out.append((prefix + name, int(v)))
    return out


summary = {"counts": {}, "types": {}, "qos": {}, "frames_checked": 0, "frame_mismatches": [], "errors": []}
with AnyReader([Path(path)]) as reader:
    for c in reader.connections:
        summary["types"][c.topic] = c.msgtype
        summary["qos"][c.topic] = [
            {"history": q.history.name, "depth": q.depth, "reliability": q.reliability.name,
             "durability": q.durability.name, "liveliness": q.liveliness.name,
             "deadline": [q.deadline.sec, q.deadline.nsec]}
            for q in c.ext.offered_qos_profiles]
    for c, _, raw in reader.messages():
        try:
            m = reader.deserialize(raw, c.msgtype)
        except Exception as e:  # noqa: BLE001 - every failure is reported
            if len(summary["errors"]) < 20:
                summary["errors"].append(f"{c.topic}: {e}")
            continue
        summary["counts"][c.topic] = summary["counts"].get(c.topic, 0) + 1
        if c.topic.endswith("/motion_frame"):
            ref = want.get(int(m.tick))
            if ref is None or flat(m, t.MotionFrame) != flat(ref, t.MotionFrame):
                if len(summary["frame_mismatches"]) < 20:
                    summary["frame_mismatches"].append(int(m.tick))
            summary["frames_checked"] += 1
with open(out, "w") as f:
    json.dump(summary, f, indent=1)
print(f"{sum(summary['counts'].values())} messages, {len(summary['errors'])} errors")
