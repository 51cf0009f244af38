"""Checks that a recording holds the bytes launchsim publishes on ROS 2:
subscribes ~/truck/imu with Cyclone DDS for SECONDS, re-encodes every
received message (XCDR1, as rmw_cyclonedds does) and compares it with the
recorded message of the same log time in the MCAP file found in REC_DIR.

    ros_bytes.py SECONDS REC_DIR    prints `same N diff M received K`
"""
import glob
import os
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader, InvalidSample
from cyclonedds.topic import Topic
from mcap.reader import make_reader

import ros_types as R

reps = Policy.DataRepresentation(use_cdrv0_representation=True, use_xcdrv2_representation=True)
dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
reader = DataReader(dp, Topic(dp, "rt/launchsim/truck/imu", R.Imu),
                    qos=Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(100000), reps))
got = {}
t_end = time.monotonic() + float(sys.argv[1])
while time.monotonic() < t_end:
    time.sleep(0.01)
    for m in reader.take(N=10000):
        if not isinstance(m, InvalidSample):
            got[m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec] = bytes(m.serialize())
files = glob.glob(os.path.join(sys.argv[2], "*.mcap"))
if len(files) != 1:
    raise SystemExit(f"expected one recording in {sys.argv[2]}, found {files}")
same = diff = 0
with open(files[0], "rb") as f:
    for _, _, msg in make_reader(f).iter_messages(topics=["/launchsim/truck/imu"]):
        b = got.get(msg.log_time)
        if b is None:
            continue
        if b == bytes(msg.data):
            same += 1
        else:
            diff += 1
            if diff == 1:
                print("first difference:", b[:48].hex(), bytes(msg.data)[:48].hex(), file=sys.stderr)
print(f"same {same} diff {diff} received {len(got)}")
