"""The Rust side's WW-4 launch in SciPy (bench/ww4-vs-scipy.sh): the same
equations as motion-profiles/src/ww4/{launcher,isolation,rocket,system,
flight}.rs and bm21/flight.rs, the same parameters (motion-profiles/
profiles/ww4.toml, read with tomllib, nothing hard-coded but gravity and
the flight model's assumed 70 mm aerodynamics, which ww4/flight.rs also
fixes in code), integrated by solve_ivp (RK45 and LSODA, rtol 1e-8) with
the detent's release, the exit, a rocket stopping on the guide and the
impact as terminal events and the motor's corners (the thrust's rise end,
burnout) as segment ends.

The launcher, written here from its Lagrangian (launcher.rs's doc comment),
not from the Rust code. Earth frame X forward, Y up, origin at the
platform's centre of mass S_w at rest; q = (y, a, b, ξ, φ): platform heave
and pitch, the guide on its joint relative to the platform, the rocket's
travel from the pivot and its roll; α = ε + a + b. A point of the guide at
(u along, w across) from the pivot O = (0, y) + R(a) o is
    P = (0, y) + R(a) o + u e + w n,   e = (cos α, sin α), n = (−sin α, cos α),
so with de/dα = n, dn/dα = −e its partial velocities are
    ∂P/∂y = (0, 1),  ∂P/∂a = R(a)' o + (u n − w e),  ∂P/∂b = u n − w e,
    ∂P/∂ξ = e (the moving rocket, u = ξ),
R(a)' o = (−r_O,Y, r_O,X), and its acceleration at q̈ = 0 is
    c = −ȧ² r_O − α̇² (u e + w n) + 2 ξ̇ α̇ n        (the last for the rocket).
T = Σ ½ m |Ṗ|² + ½ I_w ȧ² + Σ ½ I α̇² + ½ I_x φ̇² gives M_ij = Σ m ∂_iP·∂_jP
plus the pitch inertias (I_w on (a, a), the guide's bodies' on the (a, b)
block) and I_x on (φ, φ); d/dt ∂T/∂q̇ − ∂T/∂q = M q̈ + h with h_i = Σ m ∂_iP·c.
The bodies on the guide are kept apart (the empty guide, each loaded rocket
at its tube, the rocket being fired), each with its own mass and inertia;
launcher.rs folds them into one rigid body first (the same by the parallel
axis theorem). The generalised forces, from V and D:
    gravity  −m g ∂P_Y/∂q_i per body, −m_w g on y;
    mount i  δ_i = y + x_i sin a − s_i,  F_i = −(F_i0 + k_i δ_i + c_i δ̇_i):
             Q_y += F_i, Q_a += F_i x_i cos a;
    joint    Q_b −= τ_0 + k_31 b + c_31 ḃ;
    thrust   "guide" (the printed equations): Q_ξ = P;  "rocket": Q_i = P e·∂_iP
             (on y, a, b as well);
    roll     Q_φ = κ P.
The preloads F_10, F_20, τ_0 put the full pack's static equilibrium at q = 0.
While the detent holds (ξ, φ fixed) the rocket is one more body of the guide
at its rest place with its present mass and inertia (its thrust internal in
the guide reading, through the detent onto the guide in the rocket reading).
Released at P − m g sin α = F_d (an event), it leaves at ξ = ξ₀ + travel (an
event) and is then taken off the system, the launcher's rates continuous;
ξ̇ falling to 0 on the guide is a stuck rocket (an event). The mounts'
servos (isolation.rs): the lower ends s_i = y_ci + u_i; the stroke's lag
τ u̇ = u_cmd − u rate- and stroke-limited (τ = 0: u = u_cmd within the
stroke), u_cmd = 0 passive, k_s1 y_c + k_s2 y_p active; the carrier
standing (y_c = 0): with the profile's passive mode u stays 0.

The motor (rocket.rs): P rises linearly over rise_s to P₀ = m_p c /
(t_b − rise_s/2) and is cut at t_b; m = m₀ − I(t)/c; the inertias m₀L²/12 and
0.9 · ½ m₀ r² scale with m. The roll moment κ P with κ chosen for the
burnout spin; here from the exact integral ∫ P / I_x dt = (m₀ c / I_x0)
ln(m₀ / m(t)) (Rust: Simpson), which also gives the spin handed to the
flight, spin_at(time on guide), as ww4/flight.rs does.

The flight (bm21/flight.rs, its equations written out here): 12 states
V, γ, χ, ϑ, ψ, ν, ω_x, ω_y, ω_z, X, Y, H; the ISA atmosphere, the assumed
drag law (Fritsch-Carlson cubic, tangents zero at the ends), the normal
force, static and damping moments, the gyroscopic terms in the non-rolling
frame; a constant thrust P₀ to burnout with the mass linear in time, shifted
so that both continue the guide's past the rise (ww4/flight.rs); started at the exit from the rocket's earth velocity
(V, γ, χ), the guide's direction (ϑ = α), ω_y = −α̇ and the spin, its clock
at the time on guide; cut at H = 0 descending. Range along X, deviation
−Y (positive right), apex the largest H (an event at γ = 0).

The start height: the rocket's centre of mass above the ground, the ground
guide.pivot_height_m below the pivot's rest place, i.e. pivot_height +
P_Y − o_Y. Until this twin was written ww4/model.rs gave the flight
pivot_height + P_Y (P_Y is from the platform's centre of mass, not from the
pivot): o_Y = 0.4 m too high, the range 1.57 m (0.023 %) long. --rust-height
starts the flight where that code did (with it the twin's range met the old
Rust range to 2e-8; the code is fixed now, so the default is the comparison).

Case: one launch of the profile's first tube, ignited at 0.05 s, the launcher
followed to 1.5 s, the rocket flown to impact. Prints the same lines as
motion-profiles/examples/ww4_launch.rs per method and the median wall time
of one run (profile read, preloads, launcher, samples and peaks, flight);
the last line is all of it as JSON.

    ww4_scipy.py [RUNS] [--method RK45|LSODA]... [--profile PATH] [--rust-height]
"""
import bisect
import json
import math
import os
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

PROFILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "motion-profiles",
                       "profiles", "ww4.toml")
G = 9.80665                     # launcher and flight alike (profile.rs, bm21/flight.rs)
IGNITION_S = 0.05
END_S = 1.5
SAMPLES_S = [0.1, 0.2, 0.5, 1.0]
RTOL = 1e-8
PEAK_GRID_S = 1e-4              # the peaks: the dense output on this grid, then refined
# The launcher's state: q (5), q̇ (5), the servos' strokes (2).
Y_, A_, B_, XI, PHI = range(5)
NL = 12
ATOL_L = np.array([1e-12, 1e-12, 1e-12, 1e-11, 1e-10, 1e-10, 1e-10, 1e-10, 1e-9, 1e-8,
                   1e-12, 1e-12])
# The flight's state: V, γ, χ, ϑ, ψ, ν, ω_x, ω_y, ω_z, X, Y, H.
ATOL_F = np.array([1e-8, 1e-11, 1e-11, 1e-11, 1e-11, 1e-8, 1e-8, 1e-10, 1e-10, 1e-7, 1e-7, 1e-7])
FLIGHT_MAX_S = 600.0
# ww4/flight.rs: the 70 mm rocket flies with the 9M22U's assumed coefficients.
CN_ALPHA, STATIC_MARGIN, CMQ, CLP = 10.0, 2.0, -1000.0, -0.1
# bm21/flight.rs: the drag law's knots (Mach, C_x).
CX_KNOTS = [(0.0, 0.30), (0.6, 0.30), (0.8, 0.31), (0.9, 0.36), (1.0, 0.50), (1.1, 0.58),
            (1.2, 0.57), (1.5, 0.50), (2.0, 0.41), (2.5, 0.35), (3.0, 0.31), (4.0, 0.27)]


class Params:
    """profile.rs: the TOML's values; the preloads and the motor's constants."""

    def __init__(self, path=PROFILE):
        with open(path, "rb") as fh:
            t = tomllib.load(fh)
        pl, mo, gu, ro, pa, iso = (t[k] for k in ("platform", "mounts", "guide", "rocket", "pack",
                                                  "isolation"))
        if t["carrier"]["input"] != "standing":
            raise SystemExit("ww4_scipy.py covers the standing carrier only")
        self.mw, self.iw = pl["mass_kg"], pl["pitch_inertia_kg_m2"]
        self.o = pl["pivot_m"]
        self.xm, self.km, self.cm = mo["x_m"], mo["stiffness_n_per_m"], mo["damping_n_s_per_m"]
        self.mg, self.ig, self.gcg = gu["mass_kg"], gu["pitch_inertia_kg_m2"], gu["cg_m"]
        self.k31, self.c31 = gu["joint_stiffness_n_m_per_rad"], gu["joint_damping_n_m_s_per_rad"]
        self.eps = math.radians(gu["elevation_deg"])
        self.pivot_height = gu["pivot_height_m"]
        self.m0, self.mp, self.tb = ro["mass_kg"], ro["propellant_kg"], ro["burn_time_s"]
        self.rise, self.cx = ro["thrust_rise_s"], ro["exhaust_velocity_m_s"]
        self.d, self.length = ro["diameter_m"], ro["length_m"]
        self.spin_bo = ro["spin_at_burnout_rev_s"]
        self.fd, self.travel, self.rest = ro["detent_n"], ro["travel_m"], ro["rest_along_m"]
        self.reading = ro["thrust_reaction"]
        assert self.reading in ("guide", "rocket")
        self.tubes = pa["tubes_across_m"]
        self.mode = iso["mode"]
        self.ks1, self.ks2 = iso["carrier_gain"], iso["platform_gain"]
        self.tau, self.umax, self.vmax = (iso["servo_time_constant_s"], iso["servo_stroke_m"],
                                          iso["servo_rate_m_s"])
        # The motor.
        self.p0 = self.mp * self.cx / (self.tb - 0.5 * self.rise)
        self.it0 = self.m0 * self.length ** 2 / 12.0
        self.ix0 = 0.9 * 0.5 * self.m0 * (0.5 * self.d) ** 2
        self.kappa = (2.0 * math.pi * self.spin_bo * self.ix0
                      / (self.m0 * self.cx * math.log(self.m0 / self.mass(self.tb))))
        # The pack: the empty guide and every tube's rocket, each a body of
        # the guide (mass, along, across, pitch inertia about its centre).
        self.guide_body = (self.mg, self.gcg[0], self.gcg[1], self.ig)
        self.tube_body = [(self.m0, self.rest, w, self.it0) for w in self.tubes]
        # The preloads: static equilibrium at q = 0 with the pack full.
        q0 = [0.0] * 5
        g = self.gravity(q0, [self.guide_body] + self.tube_body)
        x1, x2 = self.xm
        # g_y − F1 − F2 = 0, g_a − x1 F1 − x2 F2 = 0 (mount forces −F_i0), τ0 = g_b.
        self.f0 = [(g[0] * x2 - g[1]) / (x2 - x1), (g[1] - g[0] * x1) / (x2 - x1)]
        self.tau0 = g[2]
        # The flight's drag law: Fritsch-Carlson tangents.
        xs = [k[0] for k in CX_KNOTS]; ys = [k[1] for k in CX_KNOTS]
        n = len(xs)
        sl = [(ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j]) for j in range(n - 1)]
        tg = [0.0] * n
        for j in range(1, n - 1):
            a, b = sl[j - 1], sl[j]
            if a * b > 0.0:
                w1 = 2.0 * (xs[j + 1] - xs[j]) + (xs[j] - xs[j - 1])
                w2 = (xs[j + 1] - xs[j]) + 2.0 * (xs[j] - xs[j - 1])
                tg[j] = (w1 + w2) / (w1 / a + w2 / b)
        self.cx_x, self.cx_y, self.cx_t = xs, ys, tg

    # ---- the motor ----
    def thrust(self, t):
        if t <= 0.0 or t >= self.tb:
            return 0.0
        return self.p0 * t / self.rise if t < self.rise else self.p0

    def impulse(self, t):
        t = min(max(t, 0.0), self.tb)
        return 0.5 * self.p0 * t * t / self.rise if t < self.rise else self.p0 * (t - 0.5 * self.rise)

    def mass(self, t):
        return self.m0 - self.impulse(t) / self.cx

    def spin_at(self, t):
        return self.kappa * self.m0 * self.cx / self.ix0 * math.log(self.m0 / self.mass(t))

    # ---- the launcher ----
    def frame(self, q):
        sa, ca = math.sin(q[1]), math.cos(q[1])
        al = self.eps + q[1] + q[2]
        s, c = math.sin(al), math.cos(al)
        ro = (ca * self.o[0] - sa * self.o[1], sa * self.o[0] + ca * self.o[1])
        return ro, (c, s), (-s, c)

    @staticmethod
    def partials(ro, e, n, u, w, rides):
        """∂P/∂(y, a, b[, ξ]) of the point (u, w) on the guide."""
        on = (u * n[0] - w * e[0], u * n[1] - w * e[1])
        cols = [(0.0, 1.0), (-ro[1] + on[0], ro[0] + on[1]), on]
        if rides:
            cols.append(e)
        return cols

    def gravity(self, q, bodies):
        ro, e, n = self.frame(q)
        out = [-self.mw * G, 0.0, 0.0]
        for m, u, w, _ in bodies:
            for i, c in enumerate(self.partials(ro, e, n, u, w, False)):
                out[i] -= m * G * c[1]
        return out

    def servo(self, i, q, qd, u):
        """isolation.rs: the stroke acting and its rate (standing carrier)."""
        if self.mode == "off-faulted":
            return u, 0.0
        if self.mode == "active":
            x = self.xm[i]
            cmd = self.ks2 * (q[0] + x * math.sin(q[1]))
            cmd_rate = self.ks2 * (qd[0] + x * math.cos(q[1]) * qd[1])
        else:
            cmd, cmd_rate = 0.0, 0.0
        if self.tau <= 0.0:
            return (min(max(cmd, -self.umax), self.umax),
                    0.0 if abs(cmd) >= self.umax else cmd_rate)
        rate = min(max((cmd - u) / self.tau, -self.vmax), self.vmax)
        if (u >= self.umax and rate > 0.0) or (u <= -self.umax and rate < 0.0):
            rate = 0.0
        return min(max(u, -self.umax), self.umax), rate


class Phase:
    """One stretch of the launch: the guide's bodies and the rocket's state."""

    def __init__(self, p, bodies, tube=None, ignited=None, free=False, stuck=False):
        self.p, self.bodies, self.tube, self.ignited = p, bodies, tube, ignited
        # Stuck (held at burnout, or stopped on the guide): rigid with the
        # guide again, as while held (system.rs: held = not released or stuck).
        self.free, self.stuck = free and not stuck, stuck
        self.nfev = 0

    def rhs(self, t, s):
        self.nfev += 1
        p = self.p
        q, qd = s[0:5], s[5:10]
        ro, e, n = p.frame(q)
        ad, ald = qd[1], qd[1] + qd[2]
        nd = 5 if self.free else 3
        M = np.zeros((nd, nd))
        rhs = np.zeros(nd)
        M[0, 0] += p.mw
        M[1, 1] += p.iw
        rhs[0] -= p.mw * G
        pitch = 0.0
        co = (-ad * ad * ro[0], -ad * ad * ro[1])
        bodies = list(self.bodies)
        rocket = None
        if self.tube is not None:
            tr = t - self.ignited
            m = p.mass(tr)
            k = m / p.m0
            rocket = (m, q[XI], p.tubes[self.tube], p.it0 * k, p.ix0 * k, p.thrust(tr))
            if not self.free:
                bodies.append(rocket[:4])
        for m, u, w, ip in bodies:
            cols = p.partials(ro, e, n, u, w, False)
            c = (co[0] - ald * ald * (u * e[0] + w * n[0]), co[1] - ald * ald * (u * e[1] + w * n[1]))
            for i in range(3):
                ci = cols[i]
                for j in range(3):
                    M[i, j] += m * (ci[0] * cols[j][0] + ci[1] * cols[j][1])
                rhs[i] -= m * (ci[0] * c[0] + ci[1] * c[1]) + m * G * ci[1]
            pitch += ip
        if rocket is not None:
            m, u, w, ip, ix, thrust = rocket
            if self.free:
                cols = p.partials(ro, e, n, u, w, True)
                vxi = qd[XI]
                c = (co[0] - ald * ald * (u * e[0] + w * n[0]) + 2.0 * vxi * ald * n[0],
                     co[1] - ald * ald * (u * e[1] + w * n[1]) + 2.0 * vxi * ald * n[1])
                for i in range(4):
                    ci = cols[i]
                    for j in range(4):
                        M[i, j] += m * (ci[0] * cols[j][0] + ci[1] * cols[j][1])
                    rhs[i] -= m * (ci[0] * c[0] + ci[1] * c[1]) + m * G * ci[1]
                pitch += ip
                M[4, 4] += ix
                rhs[3] += thrust
                rhs[4] += p.kappa * thrust
            if p.reading == "rocket":
                # The thrust on the rocket at P along e: onto the launcher too
                # (held: through the detent).
                cols = p.partials(ro, e, n, u, w, False)
                for i in range(3):
                    rhs[i] += thrust * (cols[i][0] * e[0] + cols[i][1] * e[1])
        for i, j in ((1, 1), (1, 2), (2, 1), (2, 2)):
            M[i, j] += pitch
        # The mounts on their servos, the joint.
        sa, ca = math.sin(q[1]), math.cos(q[1])
        ud = [0.0, 0.0]
        for i in range(2):
            u_i, ud[i] = p.servo(i, q, qd, s[10 + i])
            x = p.xm[i]
            dl = q[0] + x * sa - u_i
            dld = qd[0] + x * ca * qd[1] - ud[i]
            f = -(p.f0[i] + p.km[i] * dl + p.cm[i] * dld)
            rhs[0] += f
            rhs[1] += f * x * ca
        rhs[2] -= p.tau0 + p.k31 * q[2] + p.c31 * qd[2]
        acc = np.linalg.solve(M, rhs)
        out = np.zeros(NL)
        out[0:nd] = qd[0:nd]
        out[5:5 + nd] = acc
        out[10:12] = ud
        return out

    # Events (terminal, located by solve_ivp).
    def release(self, t, s):
        tr = t - self.ignited
        return (self.p.thrust(tr) - self.p.mass(tr) * G * math.sin(self.p.eps + s[1] + s[2])
                - self.p.fd)

    def exit(self, t, s):
        return s[XI] - (self.p.rest + self.p.travel)

    def stopped(self, t, s):
        return s[5 + XI]


def events_of(ph):
    """The phase's terminal events: the release while held, then the exit
    and ξ̇ falling to 0 (none while stuck or with no rocket)."""
    if ph.tube is None or ph.stuck:
        return []
    evs = [(ph.release, 1.0)] if not ph.free else [(ph.exit, 1.0), (ph.stopped, -1.0)]
    out = []
    for f, d in evs:
        g = lambda t, s, f=f: f(t, s)
        g.terminal, g.direction = True, d
        out.append(g)
    return out


def velocity_at(p, s, w):
    """Ṗ of the rocket at (ξ, w): the earth velocity (X, Y)."""
    q, qd = s[0:5], s[5:10]
    ro, e, n = p.frame(q)
    ald = qd[1] + qd[2]
    return [(0.0, qd[0])[k] + qd[1] * (-ro[1], ro[0])[k] + qd[XI] * e[k]
            + ald * (q[XI] * n[k] - w * e[k]) for k in range(2)]


class Launch:
    """The launch on the launcher: segments, events, samples, peaks."""

    def __init__(self, p, method):
        self.p, self.method = p, method
        self.nfev, self.segments = 0, 0
        self.dense = []            # (t0, t1, sol) of every segment
        self.events = []

    def integrate(self, ph, t0, t1, y):
        sol = solve_ivp(ph.rhs, (t0, t1), y, method=self.method, rtol=RTOL, atol=ATOL_L,
                        events=events_of(ph) or None, dense_output=True)
        if sol.status < 0:
            raise RuntimeError(sol.message)
        self.nfev += sol.nfev
        self.segments += 1
        self.dense.append((t0, float(sol.t[-1]), sol.sol))
        hit = None
        if sol.status == 1:
            hit = next(i for i, te in enumerate(sol.t_events) if len(te))
        return float(sol.t[-1]), sol.y[:, -1].copy(), hit

    def run(self):
        p = self.p
        y = np.zeros(NL)
        full = [p.guide_body] + p.tube_body
        # At rest to the ignition.
        t, y, _ = self.integrate(Phase(p, full), 0.0, IGNITION_S, y)
        tube = 0
        ign = t
        rest = [p.guide_body] + [b for k, b in enumerate(p.tube_body) if k != tube]
        y[XI], y[PHI], y[5 + XI], y[5 + PHI] = p.rest, 0.0, 0.0, 0.0
        corners = [ign + p.rise, ign + p.tb, END_S]
        out = {"ignition_s": ign, "stoppage": None}
        free, gone, stuck = False, False, False
        while t < END_S - 1e-15:
            t_stop = min(c for c in corners if c > t + 1e-15)
            if gone:
                ph = Phase(p, rest)
            else:
                ph = Phase(p, rest, tube, ign, free, stuck)
            t_new, y, hit = self.integrate(ph, t, t_stop, y)
            t = t_new
            if hit is None:
                if not gone and not free and not stuck and t >= ign + p.tb - 1e-12:
                    self.events.append(("held at burnout", t))
                    out["stoppage"] = f"held at burnout, {t:.6f} s"
                    stuck = True
                continue
            if not free:
                free = True
                self.events.append(("release", t))
                out["release_s"] = t
            elif hit == 0:
                self.events.append(("exit", t))
                q, qd = y[0:5], y[5:10]
                al = p.eps + q[1] + q[2]
                w = p.tubes[tube]
                ro, e, n = p.frame(q)
                v = velocity_at(p, y, w)
                pos_y = q[0] + ro[1] + q[XI] * e[1] + w * n[1]
                out.update(exit_s=t, on_guide_s=t - ign, exit_speed_m_s=qd[XI],
                           exit_abs_speed_m_s=math.hypot(*v),
                           exit_elev_mrad=(al - p.eps) * 1e3, exit_pitch_rate_rad_s=qd[1] + qd[2],
                           exit_height_m=max(p.pivot_height + pos_y - p.o[1], 0.0),
                           exit_spin_model_rad_s=qd[PHI], exit_spin_flight_rad_s=p.spin_at(t - ign),
                           _exit=(al, qd[1] + qd[2], v, pos_y))
                y[XI] = y[PHI] = y[5 + XI] = y[5 + PHI] = 0.0
                gone = True
            else:
                self.events.append(("stopped", t))
                out["stoppage"] = f"stopped on the guide, {t:.6f} s"
                y[5 + XI] = y[5 + PHI] = 0.0
                stuck = True
        self.samples_and_peaks(out)
        return out

    def at(self, t):
        for t0, t1, f in self.dense:
            if t0 <= t <= t1:
                return f(t)
        raise ValueError(t)

    def samples_and_peaks(self, out):
        for ts in SAMPLES_S:
            s = self.at(ts)
            out[f"heave_mm@{ts:g}"] = s[0] * 1e3
            out[f"guide_mrad@{ts:g}"] = s[2] * 1e3
            out[f"elev_mrad@{ts:g}"] = (s[1] + s[2]) * 1e3
        # The largest magnitudes: the dense output on a fine grid, then
        # refined about the best point (golden section on |value|).
        pick = {"heave": lambda s: s[0] * 1e3, "guide": lambda s: s[2] * 1e3,
                "elev": lambda s: (s[1] + s[2]) * 1e3}
        best = {k: (0.0, 0.0, None) for k in pick}
        for t0, t1, f in self.dense:
            if t1 <= t0:
                continue
            tt = np.linspace(t0, t1, max(int((t1 - t0) / PEAK_GRID_S), 2) + 1)
            ss = f(tt)
            for k, g in pick.items():
                v = g(ss)
                i = int(np.argmax(np.abs(v)))
                if abs(v[i]) > abs(best[k][0]):
                    best[k] = (float(v[i]), float(tt[i]),
                               (f, tt[max(i - 1, 0)], tt[min(i + 1, len(tt) - 1)]))
        for k, g in pick.items():
            v, tp, (f, a, b) = best[k]
            r = (math.sqrt(5.0) - 1.0) / 2.0
            for _ in range(40):
                c, d = b - r * (b - a), a + r * (b - a)
                if abs(g(f(c))) > abs(g(f(d))):
                    b = d
                else:
                    a = c
            tm = 0.5 * (a + b)
            vm = float(g(f(tm)))
            if abs(vm) > abs(v):
                v, tp = vm, tm
            unit = "mm" if k == "heave" else "mrad"
            out[f"{k}_peak_{unit}"] = v
            out[f"{k}_peak_s"] = tp


class Flight:
    """bm21/flight.rs's 12-state flight with the 70 mm rocket's data."""

    def __init__(self, p, method):
        self.p, self.method, self.nfev = p, method, 0
        # ww4/flight.rs: the constant flow P₀ / c, the mass shifted by the
        # rise's deficit P₀ rise / 2c, so that the flight's mass and thrust
        # continue the guide's past the rise.
        p0 = p.mp * p.cx / (p.tb - 0.5 * p.rise)
        self.flow = p0 / p.cx
        self.m_start = p.m0 + p0 * p.rise / (2.0 * p.cx)
        self.area = math.pi * p.d * p.d / 4.0
        self.it0 = p.it0
        self.ix0 = p.ix0

    @staticmethod
    def atmosphere(hm):
        """ISA 1976 to 32 km (extended above): density, speed of sound."""
        R, RE = 287.05287, 6356766.0
        h = RE * hm / (RE + hm)
        if h <= 11000.0:
            T = 288.15 - 0.0065 * h
            P = 101325.0 * (T / 288.15) ** (G / (0.0065 * R))
        elif h <= 20000.0:
            T = 216.65
            P = 22632.06 * math.exp(-G * (h - 11000.0) / (R * T))
        else:
            T = 216.65 + 0.001 * (h - 20000.0)
            P = 5474.889 * (T / 216.65) ** (-G / (0.001 * R))
        return P / (R * T), math.sqrt(1.4 * R * T)

    def cx(self, mach):
        xs, ys, tg = self.p.cx_x, self.p.cx_y, self.p.cx_t
        m = min(max(mach, xs[0]), xs[-1])
        i = min(max(bisect.bisect_right(xs, m) - 1, 0), len(xs) - 2)
        h = xs[i + 1] - xs[i]
        s = (m - xs[i]) / h
        return ((2 * s ** 3 - 3 * s * s + 1) * ys[i] + (s ** 3 - 2 * s * s + s) * h * tg[i]
                + (-2 * s ** 3 + 3 * s * s) * ys[i + 1] + (s ** 3 - s * s) * h * tg[i + 1])

    def rhs(self, t, s, burning):
        self.nfev += 1
        p = self.p
        v, gam, chi, th, psi, _nu, wx, wy, wz, _x, _y, h = s
        m = self.m_start - self.flow * min(max(t, 0.0), p.tb)
        ix, it = self.ix0 * m / p.m0, self.it0 * m / p.m0
        rho, a = self.atmosphere(h)
        qs = 0.5 * rho * v * v * self.area
        sg, cg, sc, cc = math.sin(gam), math.cos(gam), math.sin(chi), math.cos(chi)
        vh = (cg * cc, cg * sc, sg)
        lh = (-sc, cc, 0.0)
        nh = (-sg * cc, -sg * sc, cg)
        st, ct, sp, cp = math.sin(th), math.cos(th), math.sin(psi), math.cos(psi)
        e = (ct * cp, ct * sp, st)
        yb = (-sp, cp, 0.0)
        zb = (e[1] * yb[2] - e[2] * yb[1], e[2] * yb[0] - e[0] * yb[2], e[0] * yb[1] - e[1] * yb[0])
        ca = e[0] * vh[0] + e[1] * vh[1] + e[2] * vh[2]
        thrust = self.flow * p.cx if burning else 0.0
        cxm = self.cx(v / a)
        f = [thrust * e[k] + qs * CN_ALPHA * (e[k] - ca * vh[k]) - qs * cxm * vh[k] for k in range(3)]
        f[2] -= m * G
        exv = (e[1] * vh[2] - e[2] * vh[1], e[2] * vh[0] - e[0] * vh[2], e[0] * vh[1] - e[1] * vh[0])
        ks = qs * p.d * CN_ALPHA * STATIC_MARGIN * ca
        damp = qs * p.d * p.d / (2.0 * v)
        mx = damp * CLP * wx
        my = ks * (exv[0] * yb[0] + exv[1] * yb[1] + exv[2] * yb[2]) + damp * CMQ * wy
        mz = ks * (exv[0] * zb[0] + exv[1] * zb[1] + exv[2] * zb[2]) + damp * CMQ * wz
        fx = wz * st / ct
        dot = lambda u, w: u[0] * w[0] + u[1] * w[1] + u[2] * w[2]
        return [dot(f, vh) / m, dot(f, nh) / (m * v), dot(f, lh) / (m * v * cg), -wy, wz / ct,
                wx - fx, mx / ix, (my - ix * wx * wz + it * fx * wz) / it,
                (mz + ix * wx * wy - it * fx * wy) / it, v * cg * cc, v * cg * sc, v * sg]

    def fly(self, launch, height_as_rust=False):
        p = self.p
        al, ald, vel, pos_y = launch["_exit"]
        t0 = launch["on_guide_s"]
        h0 = p.pivot_height + pos_y if height_as_rust else launch["exit_height_m"]
        speed = math.hypot(*vel)
        s = np.array([speed, math.asin(vel[1] / speed), 0.0, al, 0.0, 0.0, p.spin_at(t0), -ald,
                      0.0, 0.0, 0.0, h0])
        impact = lambda t, y: y[11]
        impact.terminal, impact.direction = True, -1.0
        apex = lambda t, y: y[1]
        apex.terminal, apex.direction = False, -1.0
        top = s[11]
        t = t0
        for burning, t_end in ((True, p.tb), (False, t0 + FLIGHT_MAX_S)):
            if t >= t_end:
                continue
            sol = solve_ivp(lambda tt, yy: self.rhs(tt, yy, burning), (t, t_end), s,
                            method=self.method, rtol=RTOL, atol=ATOL_F, events=[impact, apex])
            if sol.status < 0:
                raise RuntimeError(sol.message)
            if len(sol.y_events[1]):
                top = max(top, float(sol.y_events[1][0][11]))
            t, s = float(sol.t[-1]), sol.y[:, -1].copy()
            if sol.status == 1 and len(sol.t_events[0]):
                break
        return {"range_m": float(s[9]), "deviation_m": -float(s[10]), "flight_s": t - t0,
                "apex_m": top, "impact_speed_m_s": float(s[0])}


def one_run(profile, method, height_as_rust):
    """One run: the profile read, the launch, the flight; the wall time of
    the first two and of the flight, s."""
    t0 = time.perf_counter()
    p = Params(profile)
    launch = Launch(p, method)
    out = launch.run()
    t1 = time.perf_counter()
    fl = Flight(p, method)
    if "_exit" in out:
        out.update(fl.fly(out, height_as_rust))
    out.pop("_exit", None)
    t2 = time.perf_counter()
    return out, (launch.nfev, fl.nfev), launch.segments, launch.events, (t1 - t0, t2 - t1)


ORDER = [("exit_s", "exit time s"), ("on_guide_s", "time on guide s"),
         ("exit_speed_m_s", "exit speed (rel. guide) m/s"),
         ("exit_abs_speed_m_s", "exit speed (earth) m/s"),
         ("exit_elev_mrad", "exit elevation − laid mrad"),
         ("exit_pitch_rate_rad_s", "exit pitch rate rad/s"),
         ("exit_height_m", "exit height above ground m")]
for _ts in SAMPLES_S:
    ORDER += [(f"heave_mm@{_ts:g}", f"heave y at {_ts:g} s mm"),
              (f"guide_mrad@{_ts:g}", f"guide b at {_ts:g} s mrad"),
              (f"elev_mrad@{_ts:g}", f"elevation a+b at {_ts:g} s mrad")]
ORDER += [("heave_peak_mm", "heave y peak mm"), ("heave_peak_s", "  at s"),
          ("guide_peak_mrad", "guide b peak mrad"), ("guide_peak_s", "  at s"),
          ("elev_peak_mrad", "elevation a+b peak mrad"), ("elev_peak_s", "  at s"),
          ("range_m", "range m"), ("deviation_m", "deviation (right +) m"),
          ("flight_s", "time of flight s"), ("apex_m", "apex m")]


def main(argv):
    runs, methods, profile, rust_height = 1, [], PROFILE, False
    it = iter(argv)
    for a in it:
        if a == "--method":
            methods.append(next(it))
        elif a == "--profile":
            profile = next(it)
        elif a == "--rust-height":
            rust_height = True
        else:
            runs = max(int(a), 1)
    methods = methods or ["RK45", "LSODA"]
    out = {"side": "scipy", "runs": runs, "rtol": RTOL, "rust_height": rust_height, "methods": {}}
    for m in methods:
        times, parts, res = [], ([], []), None
        for _ in range(runs):
            res, nfevs, segs, evs, wall = one_run(profile, m, rust_height)
            times.append(wall[0] + wall[1])
            parts[0].append(wall[0])
            parts[1].append(wall[1])
        nfev = sum(nfevs)
        times.sort()
        wall = times[len(times) // 2]
        med = [sorted(v)[len(v) // 2] for v in parts]
        print(f"scipy solve_ivp {m}: one launch, ignition at {IGNITION_S} s, {END_S} s, then the "
              f"flight; rtol {RTOL:g}, {nfev} rhs calls, {segs} launcher segments"
              + (", flight from the pre-fix Rust height" if rust_height else ""))
        for k, label in ORDER:
            if k in res:
                print(f"{label:<34} {res[k]:>16.9e}")
        print(f"{'exit spin (model, φ̇) rad/s':<34} {res.get('exit_spin_model_rad_s', math.nan):>16.9e}")
        print(f"{'exit spin (to the flight) rad/s':<34} {res.get('exit_spin_flight_rad_s', math.nan):>16.9e}")
        if res["stoppage"]:
            print(f"stoppage: {res['stoppage']}")
        print(f"median wall time of one run: {wall * 1e3:.1f} ms ({runs} runs; launcher "
              f"{med[0] * 1e3:.1f} ms, {nfevs[0]} rhs calls; flight {med[1] * 1e3:.1f} ms, "
              f"{nfevs[1]} rhs calls)")
        out["methods"][m] = {"median_s": wall, "min_s": times[0], "nfev": nfev, "segments": segs,
                             "launcher_median_s": med[0], "flight_median_s": med[1],
                             "launcher_nfev": nfevs[0], "flight_nfev": nfevs[1],
                             "stoppage": res["stoppage"], "events": evs,
                             "values": {k: v for k, v in res.items() if k != "stoppage"}}
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
