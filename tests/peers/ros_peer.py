"""A ROS 2 peer on Cyclone DDS (pinned to lo by CYCLONEDDS_URI) for the
end-to-end tests and the latency benchmark.

    ros_peer.py listen OUT_DIR SECONDS [--fire-after S] [--command-after S]
        subscribes ~/truck/imu, ~/launcher/imu, ~/truck/accel, ~/truck/twist,
        ~/events, /diagnostics; writes JSON lines per topic into OUT_DIR; with
        --fire-after calls ~/fire (std_srvs/Trigger, rq/rr topics) that many
        seconds after the first Imu and writes the reply; with --command-after
        publishes a LaunchCommand program on ~/command.
    ros_peer.py calls OUT SECONDS NAME@DELAY...
        calls the Trigger services ~/NAME (rq/rr topics) DELAY seconds after the
        first Imu, in order, and writes each reply as a JSON line to OUT;
        NAME `set_isolation=MODE[:K1F,K1R,K2F,K2R]` calls ~/set_isolation
        (launchsim_msgs/SetIsolation) instead.
    ros_peer.py platform OUT_DIR SECONDS NAME@DELAY...
        subscribes ~/platform/{pose,twist,accel}_setpoint and
        ~/platform/actuator_commands (JSON lines per topic into OUT_DIR) and
        calls the Trigger services as `calls` does (replies into
        OUT_DIR/replies.jsonl).
    ros_peer.py latency OUT SECONDS
        subscribes ~/truck/imu and writes receive time minus header stamp (ns)
        for every sample.
    ros_peer.py flood SECONDS
        writes LaunchCommands on ~/command as fast as the reliable writer
        lets it for SECONDS (fires stamped in the past: each one invalid);
        prints how many.
    ros_peer.py count OUT SECONDS
        subscribes ~/truck/imu and writes every sample's header stamp (ns),
        one per line, in arrival order (the soak compares them with the
        recording's); prints how many arrived.
"""
import json
import os
import struct
import sys
import time

from cyclonedds.core import Listener, Qos, Policy, WaitSet, ReadCondition, SampleState, ViewState, InstanceState
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader, InvalidSample
from cyclonedds.topic import Topic
from cyclonedds.util import duration

import ros_types as R

# The driver node's full name (--ros-namespace + --ros-node-name).
NODE = os.environ.get("LAUNCHSIM_ROS_NODE", "/launchsim")

# Readers take both encodings RustDDS and rmw may write (XCDR1 = "CDR", XCDR2).
reps = Policy.DataRepresentation(use_cdrv0_representation=True, use_xcdrv2_representation=True)
best_effort = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(100000), reps)
reliable = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10000), reps)
writer_qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100),
                 Policy.DataRepresentation(use_cdrv0_representation=True))


def vec(v):
    return [v.x.hex(), v.y.hex(), v.z.hex()]


def stamp_ns(h):
    return h.stamp.sec * 1_000_000_000 + h.stamp.nanosec


def imu_json(m):
    return {
        "stamp": stamp_ns(m.header), "frame_id": m.header.frame_id,
        "orientation": [m.orientation.x.hex(), m.orientation.y.hex(), m.orientation.z.hex(), m.orientation.w.hex()],
        "angular_velocity": vec(m.angular_velocity),
        "linear_acceleration": vec(m.linear_acceleration),
        "covariances": list(m.orientation_covariance) + list(m.angular_velocity_covariance)
        + list(m.linear_acceleration_covariance),
    }


def listen(out_dir, seconds, fire_after, command_after):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    readers = {
        "truck_imu": DataReader(dp, Topic(dp, f"rt{NODE}/truck/imu", R.Imu), qos=best_effort),
        "launcher_imu": DataReader(dp, Topic(dp, f"rt{NODE}/launcher/imu", R.Imu), qos=best_effort),
        "truck_accel": DataReader(dp, Topic(dp, f"rt{NODE}/truck/accel", R.AccelStamped), qos=best_effort),
        "truck_twist": DataReader(dp, Topic(dp, f"rt{NODE}/truck/twist", R.TwistStamped), qos=best_effort),
        "events": DataReader(dp, Topic(dp, f"rt{NODE}/events", R.LaunchEvent), qos=reliable),
        "diagnostics": DataReader(dp, Topic(dp, "rt/diagnostics", R.DiagnosticArray), qos=reliable),
    }
    rq = DataWriter(dp, Topic(dp, f"rq{NODE}/fireRequest", R.TriggerRequest), qos=writer_qos)
    rr = DataReader(dp, Topic(dp, f"rr{NODE}/fireReply", R.TriggerResponse), qos=reliable)
    cmd = DataWriter(dp, Topic(dp, f"rt{NODE}/command", R.LaunchCommand), qos=writer_qos)
    files = {k: open(f"{out_dir}/{k}.jsonl", "w") for k in list(readers) + ["fire_reply"]}
    t_end = time.monotonic() + seconds
    first_imu = None
    fired = commanded = False
    replied = False
    guid = 0x1234_5678_9ABC_DEF0
    while time.monotonic() < t_end:
        time.sleep(0.005)
        for name, r in readers.items():
            for m in r.take(N=10000):
                if isinstance(m, InvalidSample):  # a writer went away
                    continue
                if name.endswith("imu"):
                    files[name].write(json.dumps(imu_json(m)) + "\n")
                    if first_imu is None:
                        first_imu = time.monotonic()
                elif name == "truck_accel":
                    files[name].write(json.dumps({"stamp": stamp_ns(m.header), "frame_id": m.header.frame_id,
                                                  "linear": vec(m.accel.linear), "angular": vec(m.accel.angular)}) + "\n")
                elif name == "truck_twist":
                    files[name].write(json.dumps({"stamp": stamp_ns(m.header), "frame_id": m.header.frame_id,
                                                  "linear": vec(m.twist.linear), "angular": vec(m.twist.angular)}) + "\n")
                elif name == "events":
                    e = {"seq": m.seq, "kind": m.kind, "tick": m.tick, "sender": m.sender,
                         "request_id": m.request_id, "reason": m.reason, "shots": m.shots, "text": m.text}
                    if m.kind in (10, 11):  # ROUND_EXIT, ROUND_IMPACT: as iox_events.py writes them
                        bits = [struct.unpack("<Q", struct.pack("<d", v))[0] for v in
                                (m.elevation_rad, m.traverse_rad, m.range_m, m.deviation_m, m.time_of_flight_s,
                                 m.muzzle_velocity_m_s, m.peak_pressure_pa, m.time_in_bore_s)]
                        e["round"] = " ".join(str(x) for x in
                                              ["round", m.kind, m.shot, m.tube, m.tick, m.offset_ns] + bits)
                    files[name].write(json.dumps(e) + "\n")
                else:
                    files[name].write(json.dumps({"stamp": stamp_ns(m.header), "status": [
                        {"level": s.level, "name": s.name, "message": s.message,
                         "values": {kv.key: kv.value for kv in s.values}} for s in m.status]}) + "\n")
        now = time.monotonic()
        if first_imu is not None and fire_after is not None and not fired and now - first_imu >= fire_after:
            rq.write(R.TriggerRequest(client_guid=guid, sequence_number=1, structure_needs_at_least_one_member=0))
            fired = True
        if first_imu is not None and command_after is not None and not commanded and now - first_imu >= command_after:
            cmd.write(R.LaunchCommand(request_id=77, kind=4, timing=0, time_ns=0, has_elevation=True,
                                      elevation_rad=0.5235987755982988, program="pair", shot_offsets_ns=[]))
            cmd.write(R.LaunchCommand(request_id=78, kind=1, timing=1, time_ns=-5, has_elevation=False,
                                      elevation_rad=0.0, program="", shot_offsets_ns=[]))
            commanded = True
        for m in rr.take(N=10):
            if isinstance(m, InvalidSample):
                continue
            files["fire_reply"].write(json.dumps({"guid": m.client_guid, "seq": m.sequence_number,
                                                  "success": m.success, "message": m.message}) + "\n")
            replied = True
    for f in files.values():
        f.close()
    print(f"first imu {'seen' if first_imu else 'never seen'}, fired {fired}, replied {replied}", flush=True)


def latency(out, seconds):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    r = DataReader(dp, Topic(dp, f"rt{NODE}/truck/imu", R.Imu), qos=best_effort)
    ws = WaitSet(dp)
    ws.attach(ReadCondition(r, SampleState.Any | ViewState.Any | InstanceState.Any))
    t_end = time.monotonic() + seconds
    with open(out, "w") as f:
        while time.monotonic() < t_end:
            ws.wait(duration(milliseconds=100))
            for m in r.take(N=1000):
                if isinstance(m, InvalidSample):
                    continue
                f.write(f"{time.time_ns() - stamp_ns(m.header)}\n")


def count(out, seconds):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    status = {"lost": 0, "rejected": 0}

    def lost(_reader, st):
        status["lost"] = st.total_count

    def rejected(_reader, st):
        status["rejected"] = st.total_count

    r = DataReader(dp, Topic(dp, f"rt{NODE}/truck/imu", R.Imu), qos=best_effort,
                   listener=Listener(on_sample_lost=lost, on_sample_rejected=rejected))
    ws = WaitSet(dp)
    ws.attach(ReadCondition(r, SampleState.Any | ViewState.Any | InstanceState.Any))
    t_end = time.monotonic() + seconds
    n = 0
    with open(out, "w") as f:
        while time.monotonic() < t_end:
            ws.wait(duration(milliseconds=100))
            for m in r.take(N=10000):
                if isinstance(m, InvalidSample):
                    continue
                f.write(f"{stamp_ns(m.header)}\n")
                n += 1
    # Lost: sequence numbers the reader never got (not sent, or lost on the
    # way); rejected: arrived but refused by the reader's resource limits.
    print(f"count: {n} samples, {status['lost']} reported lost, {status['rejected']} rejected", flush=True)


def flood(seconds):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    cmd = DataWriter(dp, Topic(dp, f"rt{NODE}/command", R.LaunchCommand), qos=writer_qos)
    time.sleep(1.0)  # matched before the flood starts
    t_end = time.monotonic() + seconds
    n = 0
    while time.monotonic() < t_end:
        cmd.write(R.LaunchCommand(request_id=10_000 + n, kind=1, timing=1, time_ns=-5, has_elevation=False,
                                  elevation_rad=0.0, program="", shot_offsets_ns=[]))
        n += 1
    print(f"flood: {n} commands", flush=True)


class TriggerPlan:
    """Trigger service calls NAME@DELAY, each DELAY seconds after a start
    time, over the rq/rr topics; `poll` sends what is due and writes each
    reply as a JSON line."""

    def __init__(self, dp, plan, guid_base):
        self.steps, self.sent, self.guid = [], set(), guid_base
        self.isolation = None
        for item in plan:
            name, delay = item.rsplit("@", 1)
            if name.startswith("set_isolation="):
                # launchsim_msgs/SetIsolation: MODE[:k1f,k1r,k2f,k2r]; a
                # reader per call (each sees every reply; the guid picks).
                if self.isolation is None:
                    self.isolation = (
                        Topic(dp, f"rq{NODE}/set_isolationRequest", R.SetIsolationRequest),
                        Topic(dp, f"rr{NODE}/set_isolationReply", R.SetIsolationResponse))
                rq = DataWriter(dp, self.isolation[0], qos=writer_qos)
                rr = DataReader(dp, self.isolation[1], qos=reliable)
            else:
                rq = DataWriter(dp, Topic(dp, f"rq{NODE}/{name}Request", R.TriggerRequest), qos=writer_qos)
                rr = DataReader(dp, Topic(dp, f"rr{NODE}/{name}Reply", R.TriggerResponse), qos=reliable)
            self.steps.append((name, float(delay), rq, rr))

    def request(self, k, name):
        if not name.startswith("set_isolation="):
            return R.TriggerRequest(client_guid=self.guid + k, sequence_number=k + 1,
                                    structure_needs_at_least_one_member=0)
        mode, _, gains = name.split("=", 1)[1].partition(":")
        g = [float(x) for x in gains.split(",")] if gains else [0.0] * 4
        return R.SetIsolationRequest(client_guid=self.guid + k, sequence_number=k + 1, mode=mode,
                                     set_gains=bool(gains), gains=g)

    def poll(self, first, f):
        for k, (name, delay, rq, rr) in enumerate(self.steps):
            if first is not None and k not in self.sent and time.monotonic() - first >= delay:
                rq.write(self.request(k, name))
                self.sent.add(k)
            for m in rr.take(N=10):
                # Several calls of one service share its reply topic: the
                # echoed request header says which call this answers.
                if isinstance(m, InvalidSample) or m.client_guid != self.guid + k:
                    continue
                f.write(json.dumps({"service": name, "success": m.success, "message": m.message}) + "\n")
                f.flush()


def calls(out, seconds, plan):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    imu = DataReader(dp, Topic(dp, f"rt{NODE}/truck/imu", R.Imu), qos=best_effort)
    trig = TriggerPlan(dp, plan, 0x5555)
    t_end = time.monotonic() + seconds
    first = None
    with open(out, "w") as f:
        while time.monotonic() < t_end:
            time.sleep(0.005)
            if first is None and any(not isinstance(m, InvalidSample) for m in imu.take(N=100)):
                first = time.monotonic()
            trig.poll(first, f)


def platform(out_dir, seconds, plan):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    p = f"rt{NODE}/platform"
    readers = {
        "pose": DataReader(dp, Topic(dp, f"{p}/pose_setpoint", R.PoseStamped), qos=best_effort),
        "twist": DataReader(dp, Topic(dp, f"{p}/twist_setpoint", R.TwistStamped), qos=best_effort),
        "accel": DataReader(dp, Topic(dp, f"{p}/accel_setpoint", R.AccelStamped), qos=best_effort),
        "actuators": DataReader(dp, Topic(dp, f"{p}/actuator_commands", R.Float64MultiArray), qos=best_effort),
    }
    trig = TriggerPlan(dp, plan, 0x7777)
    files = {k: open(f"{out_dir}/{k}.jsonl", "w") for k in list(readers) + ["replies"]}
    t_end = time.monotonic() + seconds
    first = None
    while time.monotonic() < t_end:
        time.sleep(0.005)
        for name, r in readers.items():
            for m in r.take(N=10000):
                if isinstance(m, InvalidSample):
                    continue
                if first is None:
                    first = time.monotonic()
                if name == "pose":
                    o = m.pose.orientation
                    j = {"stamp": stamp_ns(m.header), "frame_id": m.header.frame_id,
                         "position": vec(m.pose.position), "orientation": [o.x.hex(), o.y.hex(), o.z.hex(), o.w.hex()]}
                elif name == "twist":
                    j = {"stamp": stamp_ns(m.header), "linear": vec(m.twist.linear), "angular": vec(m.twist.angular)}
                elif name == "accel":
                    j = {"stamp": stamp_ns(m.header), "linear": vec(m.accel.linear), "angular": vec(m.accel.angular)}
                else:
                    j = {"labels": [d.label for d in m.layout.dim], "data": [x.hex() for x in m.data]}
                files[name].write(json.dumps(j) + "\n")
        trig.poll(first, files["replies"])
    for f in files.values():
        f.close()


def arg(flag):
    return float(sys.argv[sys.argv.index(flag) + 1]) if flag in sys.argv else None


if sys.argv[1] == "listen":
    listen(sys.argv[2], float(sys.argv[3]), arg("--fire-after"), arg("--command-after"))
elif sys.argv[1] == "calls":
    calls(sys.argv[2], float(sys.argv[3]), sys.argv[4:])
elif sys.argv[1] == "platform":
    platform(sys.argv[2], float(sys.argv[3]), sys.argv[4:])
elif sys.argv[1] == "latency":
    latency(sys.argv[2], float(sys.argv[3]))
elif sys.argv[1] == "flood":
    flood(float(sys.argv[2]))
elif sys.argv[1] == "count":
    count(sys.argv[2], float(sys.argv[3]))
