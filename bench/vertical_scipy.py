"""The Rust side's vertical-sweep model in SciPy (bench/vertical-vs-scipy.sh):
BM-21 vertical 5 DOF from Table 1 (the same elements as
motion-profiles/src/bm21/vertical.rs), the same three-phase force at the same
tube points, 5 shots at Ts = 0.40..0.60 s; solve_ivp RK45 with max_step
bounding the step below the force's shortest phase. Prints the bounce angle
at 0.121 s after each shot and the wall time per sweep."""
import math
import os
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

k1 = k2 = 165000.0; c1 = c2 = 1000.0; kt = 500000.0; ct = 205000.0
m1, mb, jx1, jx, jy = 1163.0, 11570.0, 759.0, 7639.8, 39497.9
a, b, A, B = 3.2, 0.7, 0.825, 1.15
els = [([1, -a, -A, -1, A], k1, c1), ([1, -a, A, -1, -A], k2, c2),
       ([0, 0, 0, 1, -B], kt, ct), ([0, 0, 0, 1, B], kt, ct),
       ([1, b, -B, 0, 0], 2 * kt, 2 * ct), ([1, b, B, 0, 0], 2 * kt, 2 * ct)]
K = sum(k * np.outer(g, g) for g, k, _ in els)
C = sum(c * np.outer(g, g) for g, _, c in els)
minv = 1.0 / np.array([mb, jy, jx, m1, jx1])
phi, beta = math.radians(25), math.radians(30)
u = np.array([math.cos(phi) * math.cos(beta), -math.cos(phi) * math.sin(beta), math.sin(phi)])
# The force of the bundled profile, as the Rust side reads it.
with open(os.path.join(os.path.dirname(__file__), "..", "motion-profiles", "profiles", "bm21.toml"), "rb") as fh:
    _f = tomllib.load(fh)["firing"]
F = dict(fk=_f["detent_force_n"], tk=_f["braking_time_s"], fc1=_f["guide_force_start_n"],
         fc2=_f["guide_force_end_n"], tc=_f["muzzle_exit_s"], fe=_f["exhaust_peak_n"],
         te=_f["exhaust_duration_s"])
shots = 5


def point(k):
    row, col = k // 10, k % 10
    return np.array([-2.18, -0.715 + 0.155 * col, 1.255 + 0.155 * row])


def gen(r, f):
    return np.array([f[2], r[2] * f[0] - r[0] * f[2], r[1] * f[2] - r[2] * f[1], 0.0, 0.0])


E = [gen(point(k), u) for k in range(shots)]


def along(t):
    if t < 0:
        return 0.0
    if t < F["tk"]:
        return F["fk"] * t / F["tk"]
    if t < F["tc"]:
        s = (t - F["tk"]) / (F["tc"] - F["tk"])
        return F["fc1"] + s * (F["fc2"] - F["fc1"])
    if t < F["tc"] + F["te"]:
        return -F["fe"] * math.sin(math.pi * (t - F["tc"]) / F["te"])
    return 0.0


def sweep():
    out = []
    for i in range(11):
        ts = 0.40 + 0.02 * i

        def rhs(t, y):
            q = sum(E[s] * along(t - s * ts) for s in range(shots))
            return np.concatenate([y[5:], minv * (q - K @ y[:5] - C @ y[5:])])

        times = [s * ts + F["tc"] for s in range(shots)]
        sol = solve_ivp(rhs, (0.0, times[-1]), np.zeros(10), method="RK45",
                        t_eval=times, rtol=1e-8, atol=1e-12, max_step=F["tk"] / 10)
        out.append((ts, sol.y[1]))
    return out


repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 1
t0 = time.perf_counter()
for _ in range(repeat):
    res = sweep()
dt = (time.perf_counter() - t0) / repeat
for ts, row in res:
    print("TS %.2f %s" % (ts, " ".join("%.9e" % v for v in row)))
print("RESULT scipy_sweep_s %.6f" % dt)
