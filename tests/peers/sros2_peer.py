"""A Cyclone DDS peer without credentials (pinned to lo by CYCLONEDDS_URI)
for tests/sros2.rs: what does an unauthenticated participant get from the
driver?

    sros2_peer.py SECONDS

subscribes ~/truck/imu, ~/events and /diagnostics, calls ~/fire
(std_srvs/Trigger, rq/rr topics) every 0.5 s and listens for replies; at
the end prints one JSON line: {"imu": N, "events": N, "diagnostics": N,
"requests": N, "replies": N, "reply_messages": [...]}.

The PyPI wheel of cyclonedds 11.0.1 ships no DDS Security plugin libraries
(libdds_security_auth, _ac, _crypto), so this peer cannot be given
credentials: the secured peer of the tests is a RustDDS participant.
"""
import json
import os
import sys
import time

from cyclonedds.core import Qos, Policy
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader, InvalidSample
from cyclonedds.topic import Topic
from cyclonedds.util import duration

import ros_types as R

NODE = os.environ.get("LAUNCHSIM_ROS_NODE", "/launchsim")

reps = Policy.DataRepresentation(use_cdrv0_representation=True, use_xcdrv2_representation=True)
best_effort = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1000), reps)
reliable = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(1000), reps)
writer_qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100),
                 Policy.DataRepresentation(use_cdrv0_representation=True))


def main(seconds):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    readers = {
        "imu": DataReader(dp, Topic(dp, f"rt{NODE}/truck/imu", R.Imu), qos=best_effort),
        "events": DataReader(dp, Topic(dp, f"rt{NODE}/events", R.LaunchEvent), qos=reliable),
        "diagnostics": DataReader(dp, Topic(dp, "rt/diagnostics", R.DiagnosticArray), qos=reliable),
    }
    rq = DataWriter(dp, Topic(dp, f"rq{NODE}/fireRequest", R.TriggerRequest), qos=writer_qos)
    rr = DataReader(dp, Topic(dp, f"rr{NODE}/fireReply", R.TriggerResponse), qos=reliable)
    counts = {k: 0 for k in readers}
    counts.update(requests=0, replies=0)
    messages = []
    t_end = time.monotonic() + seconds
    next_call = time.monotonic() + 0.5
    seq = 0
    while time.monotonic() < t_end:
        time.sleep(0.01)
        for name, r in readers.items():
            counts[name] += sum(1 for m in r.take(N=1000) if not isinstance(m, InvalidSample))
        if time.monotonic() >= next_call:
            seq += 1
            rq.write(R.TriggerRequest(client_guid=0x5151_5151_5151_5151, sequence_number=seq,
                                      structure_needs_at_least_one_member=0))
            counts["requests"] += 1
            next_call += 0.5
        for m in rr.take(N=10):
            if isinstance(m, InvalidSample):
                continue
            counts["replies"] += 1
            messages.append(m.message)
    counts["reply_messages"] = messages
    print(json.dumps(counts), flush=True)


if __name__ == "__main__":
    main(float(sys.argv[1]))
