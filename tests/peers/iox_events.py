"""An iceoryx2 subscriber of launchsim/events in Python (ctypes twin of
EventRecord v3), woken by the event service. Writes each round event
(ROUND_EXIT, ROUND_IMPACT) as "round KIND SHOT TUBE TICK OFFSET_NS" and the
f64 bits of elevation, traverse, range, deviation, time of flight, muzzle
velocity, peak pressure and time in bore, one per line, to OUT; stops at the
driver's STOPPING state event or after TIMEOUT seconds without an event.

    iox_events.py OUT TIMEOUT
"""
import struct
import sys
import time

import iceoryx2 as iox2
import launchsim_types as t

out_path, timeout = sys.argv[1], float(sys.argv[2])
node = t.node("launchsim-py-events")
name = iox2.ServiceName.new(t.EVENT_SERVICE)
deadline = time.monotonic() + 20.0
while True:
    try:
        svc = node.service_builder(name).publish_subscribe(t.EventRecord).open()
        ev = node.service_builder(name).event().open()
        break
    except Exception as e:  # the driver may not have created it yet
        if time.monotonic() > deadline:
            print(f"cannot open {t.EVENT_SERVICE}: {e}", file=sys.stderr)
            sys.exit(3)
        time.sleep(0.05)
sub = svc.subscriber_builder().create()
listener = ev.listener_builder().create()
print("subscribed", flush=True)
last = time.monotonic()
stopped = False
seqs = []
with open(out_path, "w") as out:
    while not stopped and time.monotonic() - last < timeout:
        listener.timed_wait(iox2.Duration.from_millis(100))
        while True:
            s = sub.receive()
            if s is None:
                break
            e = s.payload().contents
            last = time.monotonic()
            seqs.append(e.seq)
            if e.version != t.EVENT_RECORD_VERSION:
                print(f"event version {e.version}", file=sys.stderr)
                sys.exit(1)
            if e.kind in (t.EVENT_ROUND_EXIT, t.EVENT_ROUND_IMPACT):
                bits = [struct.unpack("<Q", struct.pack("<d", v))[0]
                        for v in (e.elevation_rad, e.traverse_rad, e.range_m, e.deviation_m, e.time_of_flight_s,
                                  e.muzzle_velocity_m_s, e.peak_pressure_pa, e.time_in_bore_s)]
                out.write(" ".join(str(x) for x in ["round", e.kind, e.shot, e.tube, e.tick, e.offset_ns] + bits)
                          + "\n")
            if e.kind == t.EVENT_STATE and e.reason == 2:
                stopped = True
print(f"received {len(seqs)} events, stopped {stopped}", flush=True)
if not stopped:
    sys.exit(2)
