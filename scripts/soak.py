"""The soak (issue 16): the main job for DURATION with both bridges, the
recorder, a long-lived iceoryx2 subscriber (`launchsim echo`), a long-lived
Cyclone DDS subscriber (tests/peers/ros_peer.py count), an operator firing
programs periodically (`launchsim fire`) and consoles that connect and leave
(`launchsim echo --count`, `launchsim events`, the Python iceoryx2 binding).
Run by scripts/soak inside the loopback-only network namespace.

    soak.py LAUNCHSIM DURATION_S OUT_DIR

Prints the figures and exits 1 when a promise is broken: a frame a subscriber
missed that the loop did not drop, a system allocation on the loop thread,
more than 1 MiB of resident-set growth after the warm-up (measured on the
samples taken while no short-lived client was attached: see below), a frame the
recorder did not take or a write error, or a recording the official readers
(mcap, mcap-ros2-support) do not read back complete.
"""
import json
import os
import re
import subprocess
import sys
import threading
import time

from mcap.reader import SeekingReader
from mcap_ros2.decoder import DecoderFactory

LS, DURATION, OUT = sys.argv[1], float(sys.argv[2]), sys.argv[3]
HERE = os.path.dirname(os.path.abspath(__file__))
PEERS = os.path.join(HERE, "..", "tests", "peers")
PY = sys.executable
WARMUP = min(30.0, DURATION / 2)
FIRE_EVERY, CONSOLE_EVERY = 5.0, 3.0
GROWTH_LIMIT_KIB = 1024
TOPIC_IMU = "/launchsim/truck/imu"

os.makedirs(OUT, exist_ok=True)
env = dict(os.environ, LAUNCHSIM_IOX_PREFIX=f"soak{os.getpid()}_",
           PYTHONPATH=PEERS + os.pathsep + os.path.join(HERE, "..", "bridges", "python"))


def udp_counters():
    """The namespace's UDP counters (/proc/net/snmp): datagrams the kernel dropped."""
    with open("/proc/net/snmp") as f:
        rows = [line.split() for line in f if line.startswith("Udp:")]
    out = dict(zip(rows[0][1:], map(int, rows[1][1:])))
    # The backlog drops of every CPU (loopback packets go through it).
    with open("/proc/net/softnet_stat") as f:
        out["BacklogDrops"] = sum(int(line.split()[1], 16) for line in f)
    return out


def log(msg):
    print(f"[soak {time.monotonic() - T0:7.1f}s] {msg}", flush=True)


T0 = time.monotonic()
udp0 = udp_counters()
rec_dir = os.path.join(OUT, "recordings")
drv = subprocess.Popen(
    [LS, "run", "--duration", f"{DURATION}s", "--engage-at", "0s", "--park-at", f"{DURATION - 5}s",
     "--record-dir", rec_dir, *os.environ.get("SOAK_RUN_ARGS", "").split()],
    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
lines = []
started = threading.Event()


def read_driver():
    for line in drv.stdout:
        lines.append(line.rstrip("\n"))
        if "publishing on iceoryx2" in line:
            started.set()


threading.Thread(target=read_driver, daemon=True).start()
if not started.wait(30):
    drv.kill()
    sys.exit("soak: the driver did not start:\n" + "\n".join(lines))
log(f"driver pid {drv.pid} started")

rss = []  # (seconds since start, KiB, threads)


def sample_rss():
    while drv.poll() is None:
        try:
            with open(f"/proc/{drv.pid}/status") as f:
                st = dict(line.split(":", 1) for line in f if ":" in line)
            rss.append((time.monotonic() - T0, int(st["VmRSS"].split()[0]), int(st["Threads"])))
        except (OSError, KeyError, ValueError):
            break
        time.sleep(0.25)


threading.Thread(target=sample_rss, daemon=True).start()

echo = subprocess.Popen([LS, "echo", "--every", "1000000000", "--timeout", "5s"],
                        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
ros_stamps = os.path.join(OUT, "ros_stamps.txt")
ros = subprocess.Popen([PY, os.path.join(PEERS, "ros_peer.py"), "count", ros_stamps, str(DURATION + 3)],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)

# When each short-lived client (a `fire`, a console) ran: (start, end) since T0.
# While one is attached the driver's resident set holds its command publisher's
# data segment (mapped by the driver's command subscriber, locked by
# mlockall): that is a client's footprint, not growth.
attached = []
clients = {"fire": 0, "acknowledged": 0, "rejected": 0, "unanswered": 0, "consoles": 0, "console_failures": 0}
stop = threading.Event()


def clients_may_go_on():
    """Clients stop 2 s before the run's end: after its loop the driver
    closes its services, then waits for its recording's indexer."""
    return time.monotonic() - T0 < DURATION - 2


def operator():
    k = 0
    while not stop.wait(FIRE_EVERY) and clients_may_go_on():
        args = [[], ["--program", "pair"], ["--program", "ripple-4"]][k % 3]
        k += 1
        t0 = time.monotonic() - T0
        r = subprocess.run([LS, "fire", *args], capture_output=True, text=True, env=env)
        attached.append((t0, time.monotonic() - T0))
        clients["fire"] += 1
        key = {0: "acknowledged", 1: "rejected"}.get(r.returncode, "unanswered")
        clients[key] += 1
        if key == "unanswered" and drv.poll() is None:
            log(f"fire {args} unanswered ({r.returncode}): {r.stderr.strip()}")


def consoles():
    k = 0
    while not stop.wait(CONSOLE_EVERY) and clients_may_go_on():
        cmd = [[LS, "echo", "--count", "300", "--every", "1000000", "--timeout", "2s"],
               [LS, "events", "--idle", "1s"],
               [PY, os.path.join(PEERS, "iox_frames.py"), os.devnull, "200", "2"]][k % 3]
        k += 1
        t0 = time.monotonic() - T0
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        attached.append((t0, time.monotonic() - T0))
        clients["consoles"] += 1
        if r.returncode != 0 and drv.poll() is None:
            clients["console_failures"] += 1
            log(f"console {cmd[1:3]} failed ({r.returncode}): {r.stderr.strip()[-300:]}")


threads = [threading.Thread(target=operator), threading.Thread(target=consoles)]
for t in threads:
    t.start()
drv.wait()
stop.set()
for t in threads:
    t.join()
_, echo_err = echo.communicate(timeout=30)
ros_out, _ = ros.communicate(timeout=60)
udp1 = udp_counters()
udp_dropped = {k: udp1[k] - udp0[k] for k in ("InErrors", "RcvbufErrors", "SndbufErrors", "BacklogDrops") if k in udp1}
summary = "\n".join(lines)
with open(os.path.join(OUT, "driver.txt"), "w") as f:
    f.write(summary + "\n")
log("driver stopped; checking")

failures = []


def num(pattern, text=summary):
    m = re.search(pattern, text)
    if not m:
        failures.append(f"not in the output: {pattern}")
        return 0
    return int(m.group(1))


ticks = num(r"  ticks (\d+)")
late, overruns, dropped = num(r" late (\d+)"), num(r" overruns (\d+)"), num(r" dropped (\d+)")
system_allocs = num(r"loop heap: (\d+) system allocations")
not_taken = num(r"recording: .*?; (\d+) frames not taken")
write_errors = num(r"recording: .*? (\d+) write errors")
path = re.search(r"recording: (\S+\.mcap)", summary)

# iceoryx2: echo's own account of the ticks it did not see that the loop did not drop.
m = re.search(r"echo: (\d+) frames, (\d+) gap\(s\).*?; (\d+) ticks missing, (\d+) not dropped", echo_err)
iox_frames, iox_missed = (int(m.group(1)), int(m.group(4))) if m else (0, -1)
if not m:
    failures.append(f"echo: {echo_err.strip()}")

# The recording (every part of it), through the official readers: every
# channel complete, CRCs valid.
counts, imu_stamps, files = {}, [], []
split = re.search(r"recording split into (\d+) files", summary)
if path:
    first = path.group(1)
    files = [first] + [f"{first[:-5]}.part{k:03}.mcap" for k in range(2, int(split.group(1)) + 1)] if split else [first]
try:
    for name in files:
        with open(name, "rb") as f:
            reader = SeekingReader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
            if reader.get_summary() is None:
                raise ValueError(f"{name}: no summary section")
            # Every chunk with messages (the first holds schemas and channels only).
            if not all(c.message_index_offsets for c in reader.get_summary().chunk_indexes
                       if c.message_end_time):
                raise ValueError(f"{name}: chunks without message indexes (the indexer did not run)")
            for schema, channel, message in reader.iter_messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
            for _, _, _, m in reader.iter_decoded_messages(topics=[TOPIC_IMU]):
                imu_stamps.append(m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)
except Exception as e:  # noqa: BLE001 - report whatever the reader raised
    failures.append(f"recording unreadable: {type(e).__name__}: {e}")
recorded_frames = counts.get("/launchsim/motion_frame", 0)

# DDS: the stamps the Cyclone DDS subscriber got against the recorded ones in its window.
try:
    got = [int(x) for x in open(ros_stamps)]
except OSError:
    got = []
window = [s for s in imu_stamps if got and got[0] <= s <= got[-1]]
ros_missed = len(set(window) - set(got)) if got else -1

# Growth: the median of the last N (≤ 20) quiet samples before the park (at
# DURATION - 5 s) against the median of the first N quiet ones after the
# warm-up. Quiet: no short-lived client attached from 0.5 s before the sample
# (the driver unmaps a client's segment within its 10 ms control wake-up, the
# sampler reads every 0.25 s). The long-lived subscribers stay attached in both
# windows. Transients (a chunk being compressed) are not growth either, hence
# medians; `max` and `max_with_a_client` show them.
growth = None


def quiet(t):
    return not any(a - 0.1 <= t and t <= b + 0.5 for a, b in attached)


after = [kib for t, kib, _ in rss if WARMUP <= t <= DURATION - 6 and quiet(t)]
with_client = [kib for t, kib, _ in rss if not quiet(t)]


def median(xs):
    xs = sorted(xs)
    return xs[len(xs) // 2]


N = max(1, min(20, len(after) // 4))
if after:
    growth = median(after[-N:]) - median(after[:N])

report = {
    "duration_s": DURATION, "ticks": ticks, "late": late, "overruns": overruns, "dropped": dropped,
    "iceoryx2_subscriber_frames": iox_frames, "iceoryx2_subscriber_missed": iox_missed,
    "dds_subscriber_frames": len(got), "dds_subscriber_missed": ros_missed,
    "loop_system_allocations": system_allocs,
    "rss_kib": {"start": rss[0][1] if rss else None, "after_warmup": median(after[:N]) if after else None,
                "end": median(after[-N:]) if after else None, "max": max(k for _, k, _ in rss) if rss else None,
                "growth_after_warmup": growth, "warmup_s": WARMUP, "quiet_samples": len(after),
                "max_with_a_client": max(with_client) if with_client else None},
    "threads": {"min": min(n for *_, n in rss) if rss else None, "max": max(n for *_, n in rss) if rss else None},
    "recorder_frames_not_taken": not_taken, "recorder_write_errors": write_errors,
    "recorded_frames": recorded_frames, "recorded_channels": len(counts), "recorded_files": len(files),
    "clients": clients, "udp_kernel_drops": udp_dropped,
}
with open(os.path.join(OUT, "soak.json"), "w") as f:
    json.dump(report, f, indent=1)
with open(os.path.join(OUT, "rss.txt"), "w") as f:
    # seconds, KiB, threads, 1 while a short-lived client was attached
    f.writelines(f"{t:.1f} {k} {n} {0 if quiet(t) else 1}\n" for t, k, n in rss)

if iox_missed != 0:
    failures.append(f"the iceoryx2 subscriber missed {iox_missed} frames the loop did not drop")
if ros_missed != 0:
    failures.append(f"the DDS subscriber missed {ros_missed} frames ({ros_out.strip()})")
if system_allocs != 0:
    failures.append(f"{system_allocs} system allocations on the loop thread")
if len(after) < 8:
    failures.append(f"only {len(after)} RSS samples without a short-lived client after the warm-up: no growth figure")
elif growth is None or growth > GROWTH_LIMIT_KIB:
    failures.append(f"resident set grew {growth} KiB after the {WARMUP:.0f} s warm-up (limit {GROWTH_LIMIT_KIB})")
if not_taken or write_errors:
    failures.append(f"recorder: {not_taken} frames not taken, {write_errors} write errors")
if recorded_frames != ticks:
    failures.append(f"the recording holds {recorded_frames} frames of {ticks} ticks")
if clients["unanswered"] or clients["console_failures"]:
    failures.append(f"clients: {clients}")
if drv.returncode != 0:
    failures.append(f"the driver exited {drv.returncode}")

print(f"""soak: {DURATION:.0f} s
  loop: {ticks} ticks, {late} late, {overruns} overruns, {dropped} dropped
  iceoryx2 subscriber: {iox_frames} frames, {iox_missed} missed beyond the loop's drops
  DDS subscriber: {len(got)} frames, {ros_missed} missed of the recorded ones in its window \
(kernel UDP drops in the namespace: {udp_dropped})
  loop heap: {system_allocs} system allocations
  RSS: start {report['rss_kib']['start']} KiB, after {WARMUP:.0f} s {report['rss_kib']['after_warmup']} KiB, \
end {report['rss_kib']['end']} KiB, max {report['rss_kib']['max']} KiB: grew {growth} KiB after the warm-up \
(medians of {N} of {len(after)} samples without a short-lived client; with one attached up to \
{report['rss_kib']['max_with_a_client']} KiB; threads {report['threads']['min']}-{report['threads']['max']})
  recorder: {not_taken} frames not taken, {write_errors} write errors; {recorded_frames} frames in \
{len(counts)} channels of {len(files)} file(s) read back with the official readers (CRCs checked)
  clients: {clients['fire']} fire commands ({clients['acknowledged']} acknowledged, {clients['rejected']} rejected, \
{clients['unanswered']} unanswered), {clients['consoles']} consoles came and went
  details: {OUT}""")
if failures:
    print("soak FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("soak passed")
