"""Self-test of controller_standin.py: starts the stand-in for each protocol
(over UDP, and over the pty for motion4sim and templates), drives it with a
tiny client that builds its packets with struct (a valid sequence within the
limits of motion-profiles/platforms/hexapod-6dof.toml, then bad packets),
stops it with SIGTERM and checks the report: no violation in the valid part,
every bad packet counted as what it is, the Moog state sequence, and the
fault, silent and garbage modes. Prints "ok"; exits non-zero on a failure.

    python3 tests/peers/controller_standin_selftest.py
"""
import json
import math
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
STANDIN = os.path.join(HERE, "controller_standin.py")
PLATFORM = os.path.join(HERE, "..", "..", "motion-profiles", "platforms", "hexapod-6dof.toml")
with open(PLATFORM, "rb") as _f:
    P = tomllib.load(_f)
RATE = 60.0
T = 1 / RATE
TMP = tempfile.mkdtemp(prefix="standin-selftest-")
NEUTRAL = (0.0,) * 6
DISABLE, PARK, START, LENGTH_MODE, DOF_MODE, RESET, NEW_POSITION = 220, 210, 175, 172, 170, 160, 130


class Standin:
    n = 0
    started = []

    def __init__(self, protocol, *extra, platform=PLATFORM):
        Standin.n += 1
        base = os.path.join(TMP, f"{Standin.n:02d}-{protocol}")
        self.ready, self.report_path = base + ".ready", base + ".json"
        self.p = subprocess.Popen([sys.executable, STANDIN, protocol, "--ready-file", self.ready,
                                   "--report", self.report_path, "--platform", platform,
                                   "--rate-hz", str(RATE), *extra])
        Standin.started.append(self.p)
        deadline = time.monotonic() + 10
        while not os.path.exists(self.ready):
            assert self.p.poll() is None, f"stand-in exited {self.p.returncode}"
            assert time.monotonic() < deadline, "no ready file"
            time.sleep(0.01)
        words = open(self.ready).read().split()
        self.kind = words[0]
        if self.kind == "udp":
            self.addr = (words[1], int(words[2]))
            self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self.sock.settimeout(0.2)
        else:
            self.path = words[1]
            self.fd = os.open(self.path, os.O_RDWR | os.O_NOCTTY)

    def send(self, b):
        if self.kind == "udp":
            self.sock.sendto(b, self.addr)
        else:
            os.write(self.fd, b)

    def recv(self, timeout=0.2):
        self.sock.settimeout(timeout)
        try:
            return self.sock.recv(1000)
        except socket.timeout:
            return None

    def live(self):
        with open(self.report_path) as f:
            return json.load(f)

    def wait_packets(self, n, timeout=3):
        """The live report once it counts n packets."""
        deadline = time.monotonic() + timeout
        while True:
            r = self.live()
            if r["packets"] >= n or time.monotonic() > deadline:
                return r
            time.sleep(0.05)

    def stop(self):
        self.p.send_signal(signal.SIGTERM)
        assert self.p.wait(10) == 0, f"stand-in exit {self.p.returncode}"
        r = self.live()
        assert r["final"] is True
        return r


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def kinds(r, want, what):
    check(r["violation_kinds"] == want, f"{what}: violation kinds {r['violation_kinds']}, want {want}; "
                                        f"{r['violations'][:20]}")
    check(r["violation_count"] == sum(want.values()), f"{what}: count {r['violation_count']}")


def pace(t0, i, rate):
    d = t0 + i / rate - time.monotonic()
    if d > 0:
        time.sleep(d)


def f32(x):
    return struct.unpack(">f", struct.pack(">f", x))[0]


# --- Moog -------------------------------------------------------------------

def moog(mcw, dofs=NEUTRAL, spare=0):
    return struct.pack(">I6fI", mcw, *dofs, spare)


def resp(b):
    check(b is not None and len(b) == 40, f"a 40-byte response, got {b!r}")
    faults, io, word, *fb, spare = struct.unpack(">III6fI", b)
    return faults, word & 0xF, fb


def exchange(s, b):
    s.send(b)
    return resp(s.recv())


def until_state(s, mcw, state, dofs=NEUTRAL, timeout=3):
    t0 = time.monotonic()
    i = 0
    while True:
        _, st, _ = exchange(s, moog(mcw, dofs))
        if st == state:
            return
        check(time.monotonic() - t0 < timeout, f"state {state} not reached with MCW {mcw} (at {st})")
        i += 1
        pace(t0, i, RATE)


def engage(s):
    _, st, _ = exchange(s, moog(DOF_MODE))
    check(st == 1, f"DOF_MODE answered state {st}, want 1 (idle)")
    for _ in range(3):
        check(exchange(s, moog(NEW_POSITION))[1] == 1, "NEW_POSITION at neutral while idle")
    until_state(s, START, 3)


def pkt_dofs(surge, sway, heave, roll, pitch, yaw):
    """launchsim's frame (FLU) → the packet's FRD order roll, pitch, heave, surge, yaw, lateral."""
    return (roll, -pitch, -heave, surge, -yaw, -sway)


def sine(n):
    t = n * T
    w = 2 * math.pi * 0.5
    return (0.1 * math.sin(w * t), 0.08 * math.sin(w * t + 1), 0.04 * math.sin(2 * w * t),
            math.radians(5) * math.sin(w * t), math.radians(4) * math.sin(w * t + 2),
            math.radians(6) * math.sin(w * t + 3))


def test_moog_sequence():
    s = Standin("moog", "--engage-s", "0.2", "--park-s", "0.2")
    engage(s)
    t0 = time.monotonic()
    for n in range(60):
        d = pkt_dofs(*sine(n))
        _, st, fb = exchange(s, moog(NEW_POSITION, d))
        check(st == 3, "engaged while moving")
        check(all(f32(a) == b for a, b in zip(d, fb)), f"feedback {fb} is not the command {d}")
        pace(t0, n + 1, RATE)
    time.sleep(0.6)  # the live report is rewritten every 0.5 s
    r = s.live()
    kinds(r, {}, "moog valid part")
    check(r["engaged_motion_packets"] == 60, f"engaged motion {r['engaged_motion_packets']}")
    ratio = r["velocity_ratio"]["surge"]
    check(0.55 < ratio < 0.63, f"surge velocity ratio {ratio} (0.1·π/0.5 sampled)")
    check(0.0 < r["acceleration_ratio"]["heave"] < 0.4, f"heave acceleration ratio {r['acceleration_ratio']}")
    # Bad motion while engaged, each one isolated by a START (ignored, it restarts the implied rates).
    np = lambda surge, roll=0.0: moog(NEW_POSITION, pkt_dofs(surge, 0, 0, roll, 0, 0))  # noqa: E731
    for seq in ([np(0.3)],                      # surge above 0.259: range
                [np(0.0), np(0.02)],            # 1.2 m/s: velocity
                [np(0.0), np(0.004), np(0.011)],  # 10.8 m/s²: acceleration
                [np(0.0, float("nan"))],        # non-finite roll
                [moog(LENGTH_MODE)]):           # a mode change while engaged
        exchange(s, moog(START))
        for b in seq:
            exchange(s, b)
    exchange(s, moog(START))
    exchange(s, np(0.0))
    time.sleep(0.2)                             # a gap: 0.05 m in one step is no violation
    exchange(s, np(0.05))
    until_state(s, PARK, 1)
    # Bad packets while idle.
    s.send(moog(PARK)[:31])
    check(s.recv(0.1) is None, "no answer to a 31-byte packet")
    s.send(struct.pack(">I6fI", 999, *NEUTRAL, 0))
    check(s.recv(0.1) is None, "no answer to an unknown MCW")
    exchange(s, np(0.01))                       # motion while not engaged
    exchange(s, moog(DOF_MODE, (0.1, 0, 0, 0, 0, 0)))  # DOF_MODE away from neutral
    exchange(s, moog(PARK, spare=5))
    r = s.stop()
    kinds(r, {"range": 1, "velocity": 1, "acceleration": 1, "non_finite": 1, "state": 1, "length": 1,
              "unknown_mcw": 1, "motion_not_engaged": 1, "not_neutral": 1, "spare": 1}, "moog bad part")
    check(r["malformed"] == 2, f"malformed {r['malformed']}")
    check(r["gaps"] >= 1, "the gap")
    states = [x["state"] for x in r["states"]]
    check(states == ["POWER_UP", "IDLE", "STANDBY", "ENGAGED", "PARKING", "IDLE"], f"states {states}")
    st = {x["state"]: x["t"] for x in r["states"][:4]}
    check(abs(st["ENGAGED"] - st["STANDBY"] - 0.2) < 3e-6, f"STANDBY lasts --engage-s: {r['states']}")
    check(r["first_was_dof_mode"] and r["first_mcw"] == "DOF_MODE", "first DOF_MODE")
    check(r["final_state"] == "IDLE", r["final_state"])
    check(r["mcw_counts"]["DOF_MODE"] == 2 and r["unknown_mcw"] == {"999": 1}, f"counts {r['mcw_counts']}")
    check(r["packets"] == sum(r["mcw_counts"].values()) + 2, "every packet counted")
    check([x["mcw"] for x in r["mcw_runs"][:4]] == ["DOF_MODE", "NEW_POSITION", "START", "START"],
          f"runs {r['mcw_runs'][:4]}")
    for k in ("protocol", "transport", "packets", "bytes", "malformed", "violation_count", "violations", "gaps",
              "mean_rate_hz", "max_velocity", "max_acceleration", "velocity_ratio", "acceleration_ratio",
              "first_packet_t", "last_packet_t"):
        check(k in r, f"report key {k}")


def test_moog_frame():
    """Asymmetric heave: in FRD the packet's +0.15 m heave is launchsim's −0.15 m, below −0.1."""
    text = open(PLATFORM).read().replace("[limits.heave]\nmin_m = -0.178\nmax_m = 0.178",
                                         "[limits.heave]\nmin_m = -0.1\nmax_m = 0.2")
    check("min_m = -0.1\n" in text, "platform edit")
    plat = os.path.join(TMP, "asym.toml")
    with open(plat, "w") as f:
        f.write(text)
    for frame, want in (("FRD", {"range": 1}), ("FLU", {})):
        s = Standin("moog", "--engage-s", "0.05", "--frame", frame, platform=plat)
        engage(s)
        exchange(s, moog(NEW_POSITION, (0, 0, 0.15, 0, 0, 0)))
        r = s.stop()
        kinds(r, want, f"moog --frame {frame}")
        if want:
            check("heave" in r["violations"][0] and "-0.15" in r["violations"][0], r["violations"])


def test_moog_fault():
    s = Standin("moog", "--engage-s", "0.05", "--fault-after", "0.3", "--fault-clears-after", "0.4")
    engage(s)
    t0 = time.monotonic()
    i = 0
    while True:
        faults, st, _ = exchange(s, moog(NEW_POSITION, pkt_dofs(0.001, 0, 0, 0, 0, 0)))
        if st != 3:
            break
        i += 1
        check(time.monotonic() - t0 < 2, "no fault")
        pace(t0, i, RATE)
    check((faults, st) == (1, 8), f"fault: latched {faults} state {st}")
    exchange(s, moog(NEW_POSITION, pkt_dofs(0.001, 0, 0, 0, 0, 0)))  # told: a violation now
    check(exchange(s, moog(PARK))[1] == 8, "PARK does not leave the fault")
    until_state(s, PARK, 1)
    check(exchange(s, moog(PARK))[0] == 0, "faults cleared")
    r = s.stop()
    kinds(r, {"motion_not_engaged": 1}, "moog fault")
    check(r["motion_in_flight"] == 1, f"in flight {r['motion_in_flight']}")
    states = [(x["state"], x["t"]) for x in r["states"]]
    check([x[0] for x in states] == ["POWER_UP", "IDLE", "STANDBY", "ENGAGED", "FAULT", "IDLE"], f"{states}")
    check(abs(states[4][1] - states[3][1] - 0.3) < 3e-6 and abs(states[5][1] - states[4][1] - 0.4) < 3e-6,
          f"fault times {states}")


def test_moog_reset_disable():
    s = Standin("moog", "--engage-s", "0.05", "--fault-after", "0.1")
    engage(s)
    time.sleep(0.15)
    check(exchange(s, moog(PARK))[:2] == (1, 8), "fault")
    check(exchange(s, moog(RESET))[:2] == (0, 1), "RESET clears the fault")
    check(exchange(s, moog(DISABLE))[1] == 11, "DISABLE")
    check(exchange(s, moog(START))[1] == 11, "still disabled")
    check(exchange(s, moog(RESET))[1] == 1, "RESET from DISABLED")
    r = s.stop()
    kinds(r, {}, "moog reset")
    check([x["state"] for x in r["states"]][3:] == ["ENGAGED", "FAULT", "IDLE", "DISABLED", "IDLE"],
          f"{r['states']}")


def test_moog_silent():
    s = Standin("moog", "--engage-s", "0.05", "--silent-after", "0.3")
    engage(s)
    t0 = time.monotonic()
    answered = silent = 0
    for i in range(40):
        s.send(moog(NEW_POSITION))
        b = s.recv(0.03)
        if b is None:
            silent += 1
        else:
            check(silent == 0, "an answer after the silence began")
            answered += 1
        pace(t0, i + 1, RATE)
    r = s.stop()
    kinds(r, {}, "moog silent")
    check(silent > 10 and answered > 5, f"answered {answered} silent {silent}")
    check(r["unanswered"] == silent, f"unanswered {r['unanswered']} vs {silent}")
    check(r["engaged_motion_packets"] == 40, "still checked while silent")


def test_moog_garbage():
    s = Standin("moog", "--engage-s", "0.05", "--garbage-after", "0.2")
    engage(s)
    lens = []
    t0 = time.monotonic()
    for i in range(30):
        s.send(moog(NEW_POSITION))
        b = s.recv()
        check(b is not None, "garbage mode answers")
        if len(b) == 40 and struct.unpack(">I", b[8:12])[0] & 0xF == 3:
            check(not lens, "a good answer after the garbage began")
        else:
            if len(b) == 40:
                check(struct.unpack(">I", b[8:12])[0] & 0xF == 5, "the 40-byte garbage has state 5")
            lens.append(len(b))
        pace(t0, i + 1, RATE)
    check(len(lens) > 10 and lens[0] == 13 and all(a != b for a, b in zip(lens, lens[1:]))
          and set(lens) == {13, 40}, f"garbage lengths {lens}")
    r = s.stop()
    check(r["garbage_responses"] == len(lens), f"garbage {r['garbage_responses']}")
    kinds(r, {}, "moog garbage")


def test_refusals():
    for argv, what in ((["moog", "--serial"], "moog over serial"),
                       (["template", "--template", "A<Bogus>", "--bits", "8"], "unknown placeholder"),
                       (["template", "--template", "A<Axis1a><Axis2a>", "--bits", "8", "--encoding", "decimal"],
                        "adjacent decimal placeholders"),
                       (["template", "--template", "<Axis1a>A", "--bits", "8", "--serial"], "no header for serial")):
        p = subprocess.run([sys.executable, STANDIN, *argv, "--ready-file", os.path.join(TMP, "x.ready"),
                            "--report", os.path.join(TMP, "x.json"), "--platform", PLATFORM],
                           capture_output=True, text=True, timeout=10)
        check(p.returncode == 2 and p.stderr, f"{what}: exit {p.returncode} {p.stderr!r}")


# --- framed protocols --------------------------------------------------------

def chunked(s, data, rate_chunks):
    """Writes a byte stream in uneven pieces (a stream has no packet boundaries); reopens the pty once."""
    sizes = [7, 13, 50, 1, 29, 36, 64]
    t0 = time.monotonic()
    i = pos = 0
    while pos < len(data):
        n = sizes[i % len(sizes)]
        s.send(data[pos:pos + n])
        pos += n
        i += 1
        if i == 20:  # as launchsim closing and opening the port again
            os.close(s.fd)
            s.fd = os.open(s.path, os.O_RDWR | os.O_NOCTTY)
        pace(t0, i, rate_chunks)


def run_framed(protocol, extra, frames, bad, want, serial, garbage=b"\x01\x02\x03\x04\x05"):
    """frames: valid packets (in order, 1/RATE apart in simulation time); bad: [(bytes, isolated)]."""
    s = Standin(protocol, *extra, *(["--serial"] if serial else []))
    if serial:
        # Garbage between two valid frames: one resync of len(garbage) bytes.
        half = len(frames) // 2
        stream = b"".join(frames[:half]) + garbage + b"".join(frames[half:])
        chunked(s, stream, 400)
        r = s.wait_packets(len(frames))
        check(r["packets"] == len(frames), f"{protocol} serial: {r['packets']} frames of {len(frames)}")
        kinds(r, {"resync": 1}, f"{protocol} serial valid part")
        check(f"skipped {len(garbage)} bytes" in r["violations"][0], r["violations"])
        os.close(s.fd)
        r = s.stop()
    else:
        t0 = time.monotonic()
        for i, f in enumerate(frames):
            s.send(f)
            pace(t0, i + 1, 2 * RATE)
        r = s.wait_packets(len(frames))
        kinds(r, {}, f"{protocol} udp valid part")
        check(r["packets"] == len(frames) and r["malformed"] == 0, f"{protocol}: packets {r['packets']}")
        for b in bad:
            s.send(b)
        r = s.stop()
        kinds(r, want, f"{protocol} udp bad part")
        check(r["packets"] == len(frames) + len(bad), f"{protocol}: packets {r['packets']}")
    check(r["motion_packets"] >= len(frames), f"{protocol}: motion packets {r['motion_packets']}")
    return r


def position(n=None, surge=None, belt=0, pad=b"\0" * 4, head=b"\xfc\xfc", tail=b"\x0a\x0d"):
    if n is not None:
        su, sw, he, ro, pi, ya = sine(n)
    else:
        su, sw, he, ro, pi, ya = surge, 0, 0, 0, 0, 0
    return head + struct.pack("<6fI", sw * 1000, su * 1000, he * 1000, math.degrees(ya), math.degrees(ro),
                              math.degrees(pi), belt) + pad + tail


def test_m4s_position():
    frames = [position(n) for n in range(60)]
    bad = [position(0)[:35], position(0, head=b"\xfc\xfd"), position(0, tail=b"\x0d\x0a"),
           position(surge=0.0, belt=1), position(0)[:30], position(surge=0.3)]
    for serial in (False, True):
        r = run_framed("m4s-position", [], frames, bad, {"malformed": 4, "belt": 1, "range": 1}, serial,
                       garbage=b"\xfc\x00\x11\xfc\xfc\x00")
        ratio = r["velocity_ratio"]["surge"]
        if not serial:
            check(0.55 < ratio < 0.7, f"surge velocity ratio {ratio}")


def direct(codes):
    return b"\xff\xff" + b"".join(c.to_bytes(3, "big") for c in codes) + b"\x0a\x0d"


def test_m4s_direct():
    mid = 0x7FFFFF
    a = P["actuators"]
    stroke = a["max_length_m"] - a["min_length_m"]
    frames = []
    for n in range(60):
        frames.append(direct([round(mid + 0.05 / stroke * 0xFFFFFF * math.sin(2 * math.pi * 0.5 * n * T + k))
                              for k in range(6)] + [mid, mid]))
    bad = [direct([mid] * 8)[:-1] + b"\x0a", direct([mid] * 7 + [0]), direct([mid] * 8)[:20],
           direct([0] + [mid] * 7), direct([0xFFFFFF] + [mid] * 7)]
    for serial in (False, True):
        r = run_framed("m4s-direct", [], frames, bad, {"malformed": 2, "channel": 1, "velocity": 1}, serial,
                       garbage=b"\xff\x00\x0a\x0d\xff")
        if not serial:
            check(r["limits"]["actuator1"]["max"] == a["max_length_m"], "actuator stroke")


def tcode(name, x, bits):
    """A template value's code: its fraction of the range, over 2^bits − 1."""
    if name.startswith("Axis"):
        lo, hi = P["actuators"]["min_length_m"], P["actuators"]["max_length_m"]
    else:
        lim = P["limits"][name.lower()]
        lo, hi = (lim["min_m"], lim["max_m"]) if "min_m" in lim else \
            (math.radians(lim["min_deg"]), math.radians(lim["max_deg"]))
    return round((x - lo) / (hi - lo) * ((1 << bits) - 1))


def render(template_items, values, bits, decimal, override=None):
    out = b""
    for it in template_items:
        if isinstance(it, bytes):
            out += it
        else:
            code = (override or {}).get(it, tcode(it, values[it], bits))
            out += str(code).encode() if decimal else code.to_bytes((bits + 7) // 8, "big")
    return out


def tvalues(n):
    su, sw, he, ro, pi, ya = sine(n)
    mid = (P["actuators"]["min_length_m"] + P["actuators"]["max_length_m"]) / 2
    return {"Axis1a": mid + 0.05 * math.sin(2 * math.pi * 0.5 * n * T), "Axis2a": mid - 0.04 * math.sin(
        2 * math.pi * 0.5 * n * T), "Surge": su, "Sway": sw, "Roll": ro, "Yaw": ya, "Heave": he}


def test_template_binary():
    text = "XL<Axis1a><Axis2a><Surge><Roll><13><10>"
    items = [b"XL", "Axis1a", "Axis2a", "Surge", "Roll", b"\r\n"]
    frames = [render(items, tvalues(n), 10, False) for n in range(60)]
    v0 = tvalues(0)
    bad = [b"XM" + frames[0][2:], frames[0] + b"\0", render(items, v0, 10, False, {"Axis1a": 2000})]
    for serial in (False, True):
        r = run_framed("template", ["--template", text, "--bits", "10"], frames, bad,
                       {"malformed": 2, "range": 1}, serial, garbage=b"XLXL\x01\x02")
        check(r["channels"] == ["actuator1", "actuator2", "surge", "roll"], f"channels {r['channels']}")


def test_template_decimal():
    text = "S,<Axis1a>,<Axis2a>,<Sway>,<Yaw><10>"
    items = [b"S,", "Axis1a", b",", "Axis2a", b",", "Sway", b",", "Yaw", b"\n"]
    frames = [render(items, tvalues(n), 12, True) for n in range(60)]
    v0 = tvalues(0)
    padded = render(items, v0, 12, True, {"Axis1a": 123}).replace(b"S,123,", b"S,0123,", 1)
    check(padded.startswith(b"S,0123,"), "padded frame")
    bad = [b"S,12a,1,1,1\n", padded, b"S,12345,1,1,1\n", b"S,1,2,3\n"]
    for serial in (False, True):
        run_framed("template", ["--template", text, "--bits", "12", "--encoding", "decimal"], frames, bad,
                   {"padded": 1, "malformed": 3}, serial, garbage=b"S,1,\n")
    # A last decimal value that only the next frame (or the end) ends, over the pty.
    s = Standin("template", "--template", "D<Axis1a>;<Heave>", "--bits", "8", "--encoding", "decimal",
                "--serial")
    for n in range(10):
        s.send(b"D%d;%d" % (tcode("Axis1a", tvalues(n)["Axis1a"], 8), tcode("Heave", 0.0, 8)))
        time.sleep(0.005)
    time.sleep(0.3)
    os.close(s.fd)
    r = s.stop()
    kinds(r, {}, "template trailing decimal")
    check(r["packets"] == 10 and r["unparsed_tail_bytes"] == 0, f"packets {r['packets']}")


def main():
    t0 = time.monotonic()
    tests = [test_refusals, test_moog_sequence, test_moog_frame, test_moog_fault, test_moog_reset_disable,
             test_moog_silent, test_moog_garbage, test_m4s_position, test_m4s_direct, test_template_binary,
             test_template_decimal]
    failed = 0
    for t in tests:
        t1 = time.monotonic()
        try:
            t()
            print(f"{t.__name__}: passed ({time.monotonic() - t1:.1f} s)")
        except Exception as e:  # noqa: BLE001
            failed += 1
            print(f"{t.__name__}: FAILED: {type(e).__name__}: {e}")
    for p in Standin.started:  # a failed test may leave its stand-in running
        if p.poll() is None:
            p.kill()
            p.wait()
    print(f"{time.monotonic() - t0:.1f} s")
    if failed:
        print(f"reports in {TMP}")
        sys.exit(1)
    shutil.rmtree(TMP)
    print("ok")


if __name__ == "__main__":
    main()
