"""A stand-in for a motion-platform controller, for launchsim's end-to-end
tests (no real controller is on this machine). A peer of the protocol, not a
mock: it parses every byte launchsim sends, checks it against the layout and
the platform profile's limits, runs the controller's state machine (Moog),
and writes a JSON report of what it saw. Bad input never ends it: it is
counted as a violation.

Sources (../shared/notes/platforms.md, and the issue 18 brief): the Moog
6DOF2000E-class DOF mode as in the MCIS project's `MOOG6DOF2000E.h` and
`MCIS_MB_interface.cpp` (E. Loewenthal 2018, BSD-3: command 32 bytes, response
40 bytes, big-endian, the MCW codes and machine states); motion4sim Direct and
Position modes (docs.motion4sim.com); SimTools / FlyPT Mover / SimHub style
output templates (`<Axis1a>`, `<255>`, N-bit binary or decimal).

    controller_standin.py PROTOCOL --ready-file PATH --report PATH --platform TOML
        [--serial] [--rate-hz HZ] [--duration S] [--fault-after S]
        [--fault-clears-after S] [--silent-after S] [--garbage-after S]
        [--engage-s S] [--park-s S] [--frame FRD|FLU]
        [--template TEXT --bits N [--encoding binary|decimal]]

PROTOCOL: moog (UDP only), m4s-position, m4s-direct, template. Writes
`udp 127.0.0.1 PORT` or `serial /dev/pts/N` to the ready file once it listens,
the report every 0.5 s and at the end (SIGTERM, SIGINT or --duration), exit 0.
Exit 2: bad arguments or platform file.

The report (JSON): protocol, transport, address, packets, bytes, malformed,
violation_count, violations (the first 100), violation_kinds, gaps (count;
gap_events lists them), history_resets, mean_rate_hz, motion_packets,
mean_motion_rate_hz, max_velocity, max_acceleration, velocity_ratio,
acceleration_ratio, limits, first_values, last_values (per DOF or actuator,
launchsim's frame, SI), first_packet_t, last_packet_t (s since the stand-in
started), final; plus the protocol's own (Moog: mcw_counts, mcw_runs, states,
final_state, ...; serial: resyncs, unparsed_tail_bytes).
"""
import argparse
import json
import math
import os
import random
import select
import signal
import socket
import struct
import sys
import time
import tomllib
import tty

POSE = ("surge", "sway", "heave", "roll", "pitch", "yaw")
LINEAR = ("surge", "sway", "heave")
F32_TOL = 1e-5  # m or rad: float32 rounding and then some
MAX_LISTED = 100


def fail(msg):
    print(f"controller_standin: {msg}", file=sys.stderr)
    sys.exit(2)


# --- the platform ---------------------------------------------------------

class Channel:
    """One checked value: a DOF (m, rad) or an actuator's length (m)."""

    def __init__(self, name, lo, hi, vel, acc, unit, tol=F32_TOL, label=None):
        self.name, self.lo, self.hi, self.vel, self.acc, self.unit = name, lo, hi, vel, acc, unit
        self.tol, self.label = tol, label or name
        self.max_v = 0.0
        self.max_a = 0.0

    def limits(self):
        return {"min": self.lo, "max": self.hi, "velocity": self.vel, "acceleration": self.acc,
                "unit": self.unit, "tolerance": self.tol}


def load_platform(path):
    """{dof: (min, max, velocity, acceleration)} in SI (m, rad) and the actuators' (min, max, v, a) or None."""
    try:
        with open(path, "rb") as f:
            p = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"cannot read platform {path}: {e}")
    dofs = {}
    try:
        for n in POSE:
            t = p["limits"][n]
            if n in LINEAR:
                dofs[n] = tuple(float(t[k]) for k in ("min_m", "max_m", "velocity_m_s", "acceleration_m_s2"))
            else:
                dofs[n] = tuple(math.radians(float(t[k])) for k in
                                ("min_deg", "max_deg", "velocity_deg_s", "acceleration_deg_s2"))
    except (KeyError, TypeError, ValueError) as e:
        fail(f"platform {path}: [limits.*] incomplete: {e!r}")
    act = None
    if "actuators" in p:
        try:
            a = p["actuators"]
            act = tuple(float(a[k]) for k in ("min_length_m", "max_length_m", "velocity_m_s", "acceleration_m_s2"))
        except (KeyError, TypeError, ValueError) as e:
            fail(f"platform {path}: [actuators] incomplete: {e!r}")
    for n, (lo, hi, v, acc) in dofs.items():
        if not (lo < hi and v > 0 and acc > 0):
            fail(f"platform {path}: limits.{n} not min < max with positive rates")
    return dofs, act


# --- what every protocol shares: counts, violations, the implied-rate checks ---

class Core:
    def __init__(self, args, t0):
        self.args, self.t0 = args, t0
        self.T = 1.0 / args.rate_hz
        self.packets = self.bytes = self.malformed = 0
        self.violation_count = 0
        self.violations = []
        self.kinds = {}
        self.gaps = 0
        self.gap_events = []
        self.history_resets = 0
        self.first_t = self.last_t = None
        self.motion_packets = 0
        self.first_motion_t = self.last_motion_t = None
        self.channels = []
        self.hist = []        # the last (up to) three motion packets' values
        self.hist_t = None    # arrival time of the newest of them
        self.first_values = self.last_values = None

    def now(self):
        return time.monotonic() - self.t0

    def violate(self, kind, msg):
        self.violation_count += 1
        self.kinds[kind] = self.kinds.get(kind, 0) + 1
        if len(self.violations) < MAX_LISTED:
            self.violations.append(msg)

    def packet(self, t, nbytes=0):
        """Counts one packet; its number (1-based)."""
        self.packets += 1
        self.bytes += nbytes
        if self.first_t is None:
            self.first_t = t
        self.last_t = t
        return self.packets

    def interrupt(self):
        """A non-motion packet: the implied rates start again."""
        if self.hist:
            self.history_resets += 1
        self.hist = []
        self.hist_t = None

    def motion(self, k, t, values, raw=None):
        """Checks one motion packet's values (SI, in self.channels' order)."""
        self.motion_packets += 1
        if self.first_motion_t is None:
            self.first_motion_t = t
        self.last_motion_t = t
        if self.hist and t - self.hist_t > 5 * self.T:
            self.gaps += 1
            if len(self.gap_events) < MAX_LISTED:
                self.gap_events.append({"packet": k, "t": round(t, 6), "dt_s": round(t - self.hist_t, 6)})
            self.interrupt()
        finite = True
        for i, (ch, x) in enumerate(zip(self.channels, values)):
            extra = f" ({raw[i]})" if raw else ""
            if not math.isfinite(x):
                self.violate("non_finite", f"packet {k}: {ch.label} = {x!r}{extra} not finite")
                finite = False
                continue
            lo = ch.lo - (1e-6 * abs(ch.lo) + ch.tol)
            hi = ch.hi + (1e-6 * abs(ch.hi) + ch.tol)
            if not lo <= x <= hi:
                self.violate("range", f"packet {k}: {ch.label} = {x:.9g} {ch.unit}{extra} outside "
                                      f"[{ch.lo:.9g}, {ch.hi:.9g}]")
        if not finite:
            self.interrupt()
            return
        vals = list(values)
        if self.first_values is None:
            self.first_values = vals
        self.last_values = vals
        self.hist.append(vals)
        del self.hist[:-3]
        self.hist_t = t
        T = self.T
        if len(self.hist) >= 2:
            for i, ch in enumerate(self.channels):
                v = abs(self.hist[-1][i] - self.hist[-2][i]) / T
                ch.max_v = max(ch.max_v, v)
                if v > ch.vel * (1 + 1e-3) + ch.tol / T:
                    self.violate("velocity", f"packet {k}: {ch.label} implied velocity {v:.6g} {ch.unit}/s "
                                             f"> limit {ch.vel:.6g} (from {self.hist[-2][i]:.9g} to "
                                             f"{self.hist[-1][i]:.9g})")
        if len(self.hist) >= 3:
            for i, ch in enumerate(self.channels):
                a = abs(self.hist[-1][i] - 2 * self.hist[-2][i] + self.hist[-3][i]) / (T * T)
                ch.max_a = max(ch.max_a, a)
                if a > ch.acc * (1 + 1e-3) + 2 * ch.tol / (T * T):
                    self.violate("acceleration", f"packet {k}: {ch.label} implied acceleration {a:.6g} "
                                                 f"{ch.unit}/s² > limit {ch.acc:.6g}")

    def report(self):
        def rate(n, a, b):
            return (n - 1) / (b - a) if n >= 2 and b > a else None
        names = [c.name for c in self.channels]
        return {
            "packets": self.packets, "bytes": self.bytes, "malformed": self.malformed,
            "violation_count": self.violation_count, "violations": self.violations,
            "violation_kinds": self.kinds,
            "gaps": self.gaps, "gap_events": self.gap_events, "history_resets": self.history_resets,
            "mean_rate_hz": rate(self.packets, self.first_t, self.last_t),
            "nominal_rate_hz": self.args.rate_hz,
            "motion_packets": self.motion_packets,
            "mean_motion_rate_hz": rate(self.motion_packets, self.first_motion_t, self.last_motion_t),
            "max_velocity": {c.name: c.max_v for c in self.channels},
            "max_acceleration": {c.name: c.max_a for c in self.channels},
            "velocity_ratio": {c.name: c.max_v / c.vel for c in self.channels},
            "acceleration_ratio": {c.name: c.max_a / c.acc for c in self.channels},
            "limits": {c.name: c.limits() for c in self.channels},
            "first_values": dict(zip(names, self.first_values)) if self.first_values else None,
            "last_values": dict(zip(names, self.last_values)) if self.last_values else None,
            "first_packet_t": self.first_t, "last_packet_t": self.last_t,
        }


def pose_channels(dofs, tol=F32_TOL):
    return [Channel(n, *dofs[n], "m" if n in LINEAR else "rad", tol) for n in POSE]


def actuator_channels(act, tol, n=6):
    if act is None:
        fail("the platform has no [actuators] (needed for actuator lengths)")
    return [Channel(f"actuator{i + 1}", *act, "m", tol) for i in range(n)]


# --- Moog 6DOF2000E-class, DOF mode, UDP ------------------------------------

MCW = {220: "DISABLE", 210: "PARK", 200: "LOW_LIM_EN", 190: "LOW_LIM_DIS", 180: "ENGAGE", 175: "START",
       172: "LENGTH_MODE", 170: "DOF_MODE", 160: "RESET", 150: "INHIBIT", 140: "MDA_MODE", 130: "NEW_POSITION"}
POWER_UP, IDLE, STANDBY, ENGAGED, PARKING, FAULT, DISABLED, INHIBITED = 0, 1, 2, 3, 7, 8, 11, 12
STATE_NAMES = {0: "POWER_UP", 1: "IDLE", 2: "STANDBY", 3: "ENGAGED", 7: "PARKING", 8: "FAULT", 9: "FAULT_9",
               10: "FAULT_10", 11: "DISABLED", 12: "INHIBITED"}
FAULTS = (8, 9, 10)
PKT_DOFS = ("roll", "pitch", "heave", "surge", "yaw", "lateral")


class Moog:
    name = "moog"

    def __init__(self, core, dofs, args, sock):
        self.core, self.args, self.sock = core, args, sock
        core.channels = pose_channels(dofs)
        # Packet value → launchsim frame: FRD mirrors lateral (−sway), heave, pitch, yaw.
        frd = args.frame == "FRD"
        self.sign = {"roll": 1, "pitch": -1 if frd else 1, "heave": -1 if frd else 1, "surge": 1,
                     "yaw": -1 if frd else 1, "lateral": -1 if frd else 1}
        for ch in core.channels:
            pkt = "lateral" if ch.name == "sway" else ch.name
            s = self.sign[pkt]
            ch.label = ch.name if pkt == ch.name and s == 1 else \
                f"{ch.name} ({'−' if s < 0 else ''}{pkt} of the packet)"
        self.state = POWER_UP
        self.states = [{"t": 0.0, "state": "POWER_UP", "code": 0, "cause": "start"}]
        self.counts = {}
        self.unknown = {}
        self.runs = []
        self.first_mcw = None
        self.latched = 0
        self.feedback = bytes(24)
        self.until = None          # when STANDBY or PARKING ends
        self.engaged_at = None     # the first time ENGAGED
        self.fault_at = None
        self.fault_done = self.fault_cleared = False
        self.engaged_motion = 0
        self.told = None           # the state the last real response carried
        self.in_flight = 0
        self.responses = self.garbage = self.unanswered = 0
        self.garbage_phase = 0
        self.rng = random.Random(18)

    def goto(self, state, t, cause):
        if state == self.state:
            return
        self.state = state
        self.states.append({"t": round(t, 6), "state": STATE_NAMES.get(state, str(state)), "code": state,
                            "cause": cause})
        if state == STANDBY:
            self.until = t + self.args.engage_s
        elif state == PARKING:
            self.until = t + self.args.park_s
        elif state == ENGAGED and self.engaged_at is None:
            self.engaged_at = t

    def tick(self, t):
        """The controller's own transitions, due at or before t (each at its due time)."""
        for _ in range(4):
            if self.state == STANDBY and t >= self.until:
                self.goto(ENGAGED, self.until, f"engaged after {self.args.engage_s} s in STANDBY")
            elif self.state == PARKING and t >= self.until:
                self.goto(IDLE, self.until, f"parked after {self.args.park_s} s")
            elif (self.engaged_at is not None and self.args.fault_after is not None and not self.fault_done
                  and t >= self.engaged_at + self.args.fault_after):
                self.fault_done = True
                self.fault_at = self.engaged_at + self.args.fault_after
                self.latched = 0x00000001
                self.goto(FAULT, self.fault_at, f"--fault-after {self.args.fault_after}")
            elif (self.fault_at is not None and self.args.fault_clears_after is not None and not self.fault_cleared
                  and t >= self.fault_at + self.args.fault_clears_after):
                self.fault_cleared = True
                if self.state in FAULTS:
                    self.latched = 0
                    self.goto(IDLE, self.fault_at + self.args.fault_clears_after,
                              f"fault cleared at the controller (--fault-clears-after {self.args.fault_clears_after})")
            else:
                return

    def since_engaged(self, t, s):
        return s is not None and self.engaged_at is not None and t >= self.engaged_at + s

    def datagram(self, data, addr, t):
        c = self.core
        k = c.packet(t, len(data))
        if len(data) != 32:
            c.malformed += 1
            c.violate("length", f"packet {k}: {len(data)} bytes, a Moog command is 32 ({data[:8].hex()}…)")
            c.interrupt()
            return
        mcw, spare = struct.unpack(">I", data[:4])[0], struct.unpack(">I", data[28:])[0]
        dofs = struct.unpack(">6f", data[4:28])
        name = MCW.get(mcw)
        if name is None:
            c.malformed += 1
            self.unknown[str(mcw)] = self.unknown.get(str(mcw), 0) + 1
            c.violate("unknown_mcw", f"packet {k}: unknown MCW {mcw}")
            c.interrupt()
            return
        self.counts[name] = self.counts.get(name, 0) + 1
        if self.first_mcw is None:
            self.first_mcw = name
        if spare != 0:
            c.violate("spare", f"packet {k}: {name} spare word {spare:#x}, must be 0")
        self.tick(t)
        if self.state == POWER_UP:
            self.goto(IDLE, t, f"first packet ({name})")
        sname = STATE_NAMES.get(self.state, str(self.state))
        if self.runs and self.runs[-1]["mcw"] == name and self.runs[-1]["state"] == sname:
            self.runs[-1]["count"] += 1
        elif len(self.runs) < 300:
            self.runs.append({"mcw": name, "state": sname, "count": 1, "t": round(t, 6)})
        self.handle(name, dofs, data, k, t)
        self.respond(addr, t)

    def handle(self, name, dofs, data, k, t):
        c, s = self.core, self.state
        neutral = all(abs(v) <= 1e-6 for v in dofs)
        sname = STATE_NAMES.get(s, str(s))
        motion = False
        pose = ", ".join(f"{n} {v:.6g}" for n, v in zip(PKT_DOFS, dofs))
        if name in ("NEW_POSITION", "DOF_MODE"):
            self.feedback = data[4:28]
        if name == "DISABLE":
            self.goto(DISABLED, t, f"DISABLE (packet {k})")
        elif name == "INHIBIT":
            self.goto(INHIBITED, t, f"INHIBIT (packet {k})")
        elif s == ENGAGED:
            if name == "NEW_POSITION":
                motion = True
                self.engaged_motion += 1
                vals = {n: v * self.sign[n] for n, v in zip(PKT_DOFS, dofs)}
                vals["sway"] = vals.pop("lateral")
                c.motion(k, t, [vals[n] for n in POSE])
            elif name == "PARK":
                self.goto(PARKING, t, f"PARK (packet {k})")
            elif name not in ("START", "ENGAGE", "DOF_MODE"):
                c.violate("state", f"packet {k}: {name} while ENGAGED")
        else:
            if name == "NEW_POSITION" and not neutral:
                if self.told == ENGAGED:
                    # The controller left ENGAGED on its own and has not said so yet.
                    self.in_flight += 1
                else:
                    c.violate("motion_not_engaged", f"packet {k}: motion while not engaged ({sname}): {pose}")
            elif name == "DOF_MODE" and not neutral:
                c.violate("not_neutral", f"packet {k}: DOF_MODE with a non-neutral pose in {sname}: {pose}")
            if s == IDLE:
                if name in ("START", "ENGAGE"):
                    self.goto(STANDBY, t, f"{name} (packet {k})")
            elif s == STANDBY:
                if name == "PARK":
                    self.goto(PARKING, t, f"PARK (packet {k})")
                elif name not in ("START", "ENGAGE", "NEW_POSITION", "DOF_MODE"):
                    c.violate("state", f"packet {k}: {name} while STANDBY")
            elif s in FAULTS or s in (DISABLED, INHIBITED):
                if name == "RESET":
                    self.latched = 0
                    self.goto(IDLE, t, f"RESET (packet {k})")
        if not motion:
            c.interrupt()

    def respond(self, addr, t):
        a = self.args
        if self.since_engaged(t, a.silent_after):
            self.unanswered += 1
            return
        word = self.state & 0xF
        if self.since_engaged(t, a.garbage_after):
            self.garbage += 1
            self.garbage_phase ^= 1
            if self.garbage_phase:
                out = bytes(self.rng.getrandbits(8) for _ in range(13))
            else:
                out = struct.pack(">III", self.latched, 0, 5) + self.feedback + bytes(4)
        else:
            out = struct.pack(">III", self.latched, 0, word) + self.feedback + bytes(4)
            self.told = self.state
            self.responses += 1
        try:
            self.sock.sendto(out, addr)
        except OSError:
            pass

    def report(self):
        return {
            "frame": self.args.frame, "mcw_counts": self.counts, "unknown_mcw": self.unknown,
            "mcw_runs": self.runs, "states": self.states, "engaged_motion_packets": self.engaged_motion,
            "first_mcw": self.first_mcw, "first_was_dof_mode": self.first_mcw == "DOF_MODE",
            "final_state": STATE_NAMES.get(self.state, str(self.state)), "final_state_code": self.state,
            "latched_faults": self.latched, "responses": self.responses, "garbage_responses": self.garbage,
            "unanswered": self.unanswered, "motion_in_flight": self.in_flight,
        }


# --- framed protocols: motion4sim Position and Direct, templates ------------

class Fixed:
    """A fixed-length frame with a header and a trailer."""
    header = trailer = b""
    length = 0

    def parse(self, buf, final):
        if len(buf) < self.length:
            if final:
                return "bad", f"{len(buf)} bytes, a frame is {self.length}", None
            n = min(len(buf), len(self.header))
            return ("more", None, None) if buf[:n] == self.header[:n] else ("bad", "header", None)
        if final and len(buf) != self.length:
            return "bad", f"{len(buf)} bytes, a frame is {self.length}", None
        if buf[:len(self.header)] != self.header:
            return "bad", f"header {buf[:len(self.header)].hex()}, not {self.header.hex()}", None
        if buf[self.length - len(self.trailer):self.length] != self.trailer:
            return "bad", f"trailer {buf[self.length - len(self.trailer):self.length].hex()}, " \
                          f"not {self.trailer.hex()}", None
        return "ok", self.length, buf[:self.length]

    def report(self):
        return {}


class M4sPosition(Fixed):
    name = "m4s-position"
    header, trailer, length = b"\xfc\xfc", b"\x0a\x0d", 36

    def __init__(self, core, dofs, args):
        self.core = core
        core.channels = pose_channels(dofs)

    def frame(self, f, k, t):
        c = self.core
        sway, surge, heave, yaw, roll, pitch = struct.unpack("<6f", f[2:26])
        belt = struct.unpack("<I", f[26:30])[0]
        if belt != 0:
            c.violate("belt", f"packet {k}: belt {belt:#x}, must be 0")
        if f[30:34] != bytes(4):
            c.violate("pad", f"packet {k}: pad {f[30:34].hex()}, must be 0")
        raw = [f"{surge!r} mm", f"{sway!r} mm", f"{heave!r} mm", f"{roll!r}°", f"{pitch!r}°", f"{yaw!r}°"]
        c.motion(k, t, [surge / 1000, sway / 1000, heave / 1000, math.radians(roll), math.radians(pitch),
                        math.radians(yaw)], raw)


class M4sDirect(Fixed):
    name = "m4s-direct"
    header, trailer, length = b"\xff\xff", b"\x0a\x0d", 28
    FULL, MID = 0xFFFFFF, 0x7FFFFF

    def __init__(self, core, act, args):
        self.core = core
        core.channels = actuator_channels(act, 0.0)
        self.lo, self.hi = act[0], act[1]
        for ch in core.channels:
            ch.tol = (self.hi - self.lo) / self.FULL  # one code step

    def frame(self, f, k, t):
        c = self.core
        codes = [int.from_bytes(f[2 + 3 * i:5 + 3 * i], "big") for i in range(8)]
        for i in (6, 7):
            if codes[i] != self.MID:
                c.violate("channel", f"packet {k}: channel {i + 1} = {codes[i]:#08x}, unused channels are 0x7fffff")
        c.motion(k, t, [self.lo + x / self.FULL * (self.hi - self.lo) for x in codes[:6]],
                 [f"code {x:#08x}" for x in codes[:6]])


AXES = {}
for _i in range(1, 7):
    AXES[f"axis{_i}"] = AXES[f"axis{_i}a"] = f"actuator{_i}"
for _n in POSE:
    AXES[_n] = _n


def parse_template(text):
    """[('lit', bytes) | ('val', channel name)], literals merged; ValueError if not a template."""
    items = []

    def lit(b):
        if items and items[-1][0] == "lit":
            items[-1] = ("lit", items[-1][1] + b)
        else:
            items.append(("lit", b))
    i = 0
    while i < len(text):
        if text[i] == "<":
            j = text.find(">", i)
            if j < 0:
                raise ValueError(f"'<' at {i} without '>'")
            tok = text[i + 1:j]
            if tok.isdigit():
                if int(tok) > 255:
                    raise ValueError(f"<{tok}>: a literal byte is 0..255")
                lit(bytes([int(tok)]))
            elif tok.lower() in AXES:
                items.append(("val", AXES[tok.lower()]))
            else:
                raise ValueError(f"unknown placeholder <{tok}>")
            i = j + 1
        else:
            lit(text[i].encode("utf-8"))
            i += 1
    if not any(k == "val" for k, _ in items):
        raise ValueError("no placeholder")
    return items


class Template:
    name = "template"

    def __init__(self, core, dofs, act, args):
        self.core, self.args = core, args
        try:
            self.items = parse_template(args.template)
        except ValueError as e:
            fail(f"--template {args.template!r}: {e}")
        if not 1 <= args.bits <= 32:
            fail("--bits: 1 to 32")
        self.bits, self.decimal = args.bits, args.encoding == "decimal"
        self.full = (1 << self.bits) - 1
        self.nbytes = (self.bits + 7) // 8
        self.maxdigits = len(str(self.full))
        self.header = self.items[0][1] if self.items[0][0] == "lit" else b""
        if args.serial and not self.header:
            fail("--serial needs a template that begins with a literal byte (to find the frames)")
        if self.decimal:
            for (k1, v1), nxt in zip(self.items, self.items[1:] + [("lit", self.header if args.serial else b"")]):
                if k1 == "val" and nxt[0] == "val":
                    fail("--encoding decimal: two placeholders side by side cannot be told apart")
                if k1 == "val" and nxt[1][:1].isdigit():
                    fail("--encoding decimal: a digit right after a placeholder cannot be told apart")
        names = []
        for k1, v in self.items:
            if k1 == "val" and v not in names:
                names.append(v)
        self.names = names
        chans = []
        for n in names:
            if n.startswith("actuator"):
                if act is None:
                    fail("the platform has no [actuators] (the template has actuator placeholders)")
                lo, hi, v, a = act
                unit = "m"
            else:
                lo, hi, v, a = dofs[n]
                unit = "m" if n in LINEAR else "rad"
            chans.append(Channel(n, lo, hi, v, a, unit, (hi - lo) / self.full))
        core.channels = chans

    def parse(self, buf, final):
        pos, codes = 0, []
        more = ("bad", "short", None) if final else ("more", None, None)
        for kind, v in self.items:
            if kind == "lit":
                have = buf[pos:pos + len(v)]
                if have != v[:len(have)]:
                    return "bad", f"byte {pos}: {have.hex()}, the template has {v.hex()}", None
                if len(have) < len(v):
                    return more
                pos += len(v)
            elif not self.decimal:
                if len(buf) - pos < self.nbytes:
                    return more
                codes.append((v, int.from_bytes(buf[pos:pos + self.nbytes], "big"), False))
                pos += self.nbytes
            else:
                j = pos
                while j < len(buf) and 0x30 <= buf[j] <= 0x39 and j - pos <= self.maxdigits:
                    j += 1
                if j - pos > self.maxdigits:
                    return "bad", f"byte {pos}: more than {self.maxdigits} digits for <{v}>", None
                if j == len(buf) and not final:
                    return more
                if j == pos:
                    return "bad", f"byte {pos}: no digits for <{v}>", None
                d = buf[pos:j]
                codes.append((v, int(d), len(d) > 1 and d[:1] == b"0"))
                pos = j
        if final and pos != len(buf):
            return "bad", f"{len(buf) - pos} bytes after the frame", None
        return "ok", pos, codes

    def frame(self, codes, k, t):
        c = self.core
        seen = {}
        for n, code, padded in codes:
            if padded:
                c.violate("padded", f"packet {k}: <{n}> written with leading zeros")
            if n in seen and seen[n] != code:
                c.violate("repeat", f"packet {k}: <{n}> twice with different codes {seen[n]} and {code}")
            seen.setdefault(n, code)
        vals, raw = [], []
        for ch in c.channels:
            code = seen[ch.name]
            vals.append(ch.lo + code / self.full * (ch.hi - ch.lo))
            raw.append(f"code {code}" + (f" > {self.full}" if code > self.full else ""))
        c.motion(k, t, vals, raw)

    def report(self):
        return {"template": self.args.template, "bits": self.bits, "encoding": self.args.encoding,
                "channels": self.names}


# --- transports ----------------------------------------------------------------

class Stream:
    """A byte stream (serial): frames found by the protocol's header, bytes skipped to find them counted."""

    def __init__(self, core, proto):
        self.core, self.proto = core, proto
        self.buf = b""
        self.skipped = 0
        self.skips = 0

    def skip(self, n):
        if n > 0:
            if self.skipped == 0:
                self.core.interrupt()
            self.skipped += n
            self.buf = self.buf[n:]

    def flush_skipped(self, before):
        if self.skipped:
            c = self.core
            c.malformed += 1
            self.skips += 1
            c.violate("resync", f"skipped {self.skipped} bytes to find a frame ({before})")
            self.skipped = 0

    def feed(self, data, t):
        c = self.core
        c.bytes += len(data)
        self.buf += data
        h = self.proto.header
        while self.buf:
            i = self.buf.find(h)
            if i < 0:
                keep = 0
                for n in range(min(len(h) - 1, len(self.buf)), 0, -1):
                    if self.buf.endswith(h[:n]):
                        keep = n
                        break
                self.skip(len(self.buf) - keep)
                break
            self.skip(i)
            status, n, payload = self.proto.parse(self.buf, False)
            if status == "more":
                break
            if status == "bad":
                self.skip(1)
                continue
            self.take(n, payload, t)

    def take(self, n, payload, t):
        c = self.core
        self.flush_skipped(f"before packet {c.packets + 1}")
        self.buf = self.buf[n:]
        k = c.packet(t)
        guard(c, k, self.proto.frame, payload, k, t)

    def finish(self, t):
        """The end: a frame that only the end of the stream ends (a template's last decimal) is taken."""
        if self.buf.startswith(self.proto.header):
            status, n, payload = self.proto.parse(self.buf, True)
            if status == "ok":
                self.take(n, payload, t)
        self.flush_skipped("at the end of the stream")

    def report(self):
        return {"resyncs": self.skips, "unparsed_tail_bytes": len(self.buf)}


def guard(core, k, fn, *a):
    """Runs a decoder; an exception is the input's fault, counted, never the end of the stand-in."""
    try:
        fn(*a)
    except Exception as e:  # noqa: BLE001 -- bad input must not end the peer
        core.violate("undecodable", f"packet {k}: cannot decode: {type(e).__name__}: {e}")
        core.interrupt()


# --- main ------------------------------------------------------------------------

def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.rename(tmp, path)


def finite(o):
    if isinstance(o, float) and not math.isfinite(o):
        return repr(o)
    if isinstance(o, dict):
        return {k: finite(v) for k, v in o.items()}
    if isinstance(o, list):
        return [finite(v) for v in o]
    return o


def main():
    ap = argparse.ArgumentParser(description="A stand-in motion-platform controller.")
    ap.add_argument("protocol", choices=["moog", "m4s-position", "m4s-direct", "template"])
    ap.add_argument("--ready-file", required=True)
    ap.add_argument("--report", required=True)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--serial", action="store_true")
    ap.add_argument("--rate-hz", type=float, default=60.0)
    ap.add_argument("--duration", type=float)
    ap.add_argument("--fault-after", type=float)
    ap.add_argument("--fault-clears-after", type=float)
    ap.add_argument("--silent-after", type=float)
    ap.add_argument("--garbage-after", type=float)
    ap.add_argument("--engage-s", type=float, default=0.5)
    ap.add_argument("--park-s", type=float, default=0.5)
    ap.add_argument("--frame", choices=["FRD", "FLU"], default="FRD")
    ap.add_argument("--template")
    ap.add_argument("--bits", type=int)
    ap.add_argument("--encoding", choices=["binary", "decimal"], default="binary")
    args = ap.parse_args()
    if not (args.rate_hz > 0 and math.isfinite(args.rate_hz)):
        fail("--rate-hz must be positive")
    if args.protocol == "moog" and args.serial:
        fail("moog is UDP only (the 6DOF2000E's DOF mode is an Ethernet interface); no --serial")
    if args.protocol != "moog" and any(x is not None for x in (args.fault_after, args.fault_clears_after,
                                                                args.silent_after, args.garbage_after)):
        fail("--fault-after/--fault-clears-after/--silent-after/--garbage-after are for moog (the others answer nothing)")
    if (args.protocol == "template") != (args.template is not None):
        fail("--template is needed by, and only by, PROTOCOL template")
    if args.protocol == "template" and args.bits is None:
        fail("template needs --bits")
    dofs, act = load_platform(args.platform)

    t0 = time.monotonic()
    core = Core(args, t0)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))

    sock = master = slave = None
    if args.serial:
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        address = os.ttyname(slave)
        ready = f"serial {address}\n"
    else:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        except OSError:
            pass
        sock.bind(("127.0.0.1", 0))
        sock.setblocking(False)
        address = f"127.0.0.1:{sock.getsockname()[1]}"
        ready = f"udp 127.0.0.1 {sock.getsockname()[1]}\n"

    if args.protocol == "moog":
        proto = Moog(core, dofs, args, sock)
    elif args.protocol == "m4s-position":
        proto = M4sPosition(core, dofs, args)
    elif args.protocol == "m4s-direct":
        proto = M4sDirect(core, act, args)
    else:
        proto = Template(core, dofs, act, args)
    stream = Stream(core, proto) if args.serial else None
    start_wall = time.time()

    def report(final):
        r = {"protocol": args.protocol, "transport": "serial" if args.serial else "udp", "address": address,
             "platform": args.platform, "final": final, "elapsed_s": core.now(), "start_wall_time": start_wall}
        r.update(core.report())
        r.update(proto.report())
        if stream:
            r.update(stream.report())
        write_atomic(args.report, json.dumps(finite(r), indent=1, allow_nan=False, ensure_ascii=False) + "\n")

    report(False)
    write_atomic(args.ready_file, ready)

    fd = master if args.serial else sock.fileno()
    next_report = 0.5
    while not stop:
        t = core.now()
        if args.duration is not None and t >= args.duration:
            break
        try:
            r, _, _ = select.select([fd], [], [], 0.01)
        except (InterruptedError, OSError):
            r = []
        if r and args.serial:
            try:
                data = os.read(master, 65536)
            except (BlockingIOError, InterruptedError):
                data = b""
            except OSError:   # EIO: no writer at the moment
                data = b""
                time.sleep(0.005)
            if data:
                t = core.now()
                try:
                    stream.feed(data, t)
                except Exception as e:  # noqa: BLE001
                    core.violate("undecodable", f"stream at {t:.3f} s: {type(e).__name__}: {e}")
                    stream.buf = b""
        elif r:
            for _ in range(1000):
                try:
                    data, addr = sock.recvfrom(65536)
                except (BlockingIOError, InterruptedError):
                    break
                except OSError:
                    continue
                t = core.now()
                if args.protocol == "moog":
                    guard(core, core.packets + 1, proto.datagram, data, addr, t)
                    continue
                k = core.packet(t, len(data))
                status, reason, payload = proto.parse(data, True)
                if status == "ok":
                    guard(core, k, proto.frame, payload, k, t)
                else:
                    core.malformed += 1
                    core.violate("malformed", f"packet {k}: {reason} ({len(data)} bytes: {data[:12].hex()}…)")
                    core.interrupt()
        if args.protocol == "moog":
            proto.tick(core.now())
        if core.now() >= next_report:
            report(False)
            while next_report <= core.now():
                next_report += 0.5
    if stream:
        stream.finish(core.now())
    if args.protocol == "moog":
        proto.tick(core.now())
    report(True)
    if slave is not None:
        os.close(slave)
        os.close(master)


if __name__ == "__main__":
    main()
