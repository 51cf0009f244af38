"""The Rust side's AGS-17 model in SciPy (bench/ags17-vs-scipy.sh): the same
equations as motion-profiles/src/ags17/{ballistics,buffer,cycle,mount,gun,
model}.rs and the same parameters (motion-profiles/profiles/ags17.toml, read
with tomllib, nothing hard-coded), integrated by solve_ivp (RK45 and LSODA)
with the automatic's event functions (CycleParams::guards) as terminal
events, the state updated after each as gun.rs does (impacts through M⁻¹,
the chambering keeping the generalised momentum, the burnout setting the
`burnt` flag: no clamp of z, the burning law smooth until it is located)
and the integration restarted.

The automatic as gun.rs has it since the review fixes: after the exit the
muzzle jet pushes the body back by p S at the grenade's seat (Gun::rates,
the thrust −S G_gᵀ e per pascal); a bolt pressed into a stop (at the front
moving and pushed forwards, at the rear moving and pushed rearwards) rides
with the body (the accelerations of the bolt-locked configuration, ẍ = 0);
a stuck grenade or a burnout before the shot start jams the automatic with
plastic impulses on the grenade and the bolt (Gun::jam, momentum kept); a
closing from a recoil whose longest travel stayed short of the feed's end
feeds no round (a "short recoil" stoppage; Rust samples that travel at its
sub-step ends, here at the segments' ends, where the recoil's end and the
rear stop are events); a bolt that rebounds from the front stop recoils
again.

Gravity (Mount::carrying, Ags17Profile::carried, Gun::lift): the feet's
static preloads n0 carry the loaded gun — the body, the closed bolt at
bolt_at_m, the chambered grenade at grenade_at_m and box_rounds − 1
grenades at box_at_m; the weight gone since loading lifts the body as a
generalised force: (box_rounds − 1 − in_box) × Q([0, 0, m_g g], box_at),
plus Q([0, 0, m_g g], grenade_at) while the grenade is Gone.

The tripod's unilateral feet (Mount::joint_force, Mount::reanchor). The
force law is Rust's: a foot's force is its springs' (from its anchor) and
dampers'; its normal force is N = n0 + f_z; N ≤ 0: it carries nothing
([0, 0, −n0]); N > 0: its horizontal force (spring + damper) is scaled down
to at most μ N (Coulomb, ground.friction_coefficient). That law is
continuous across N = 0 (the horizontal force goes to 0 with N), so there
is no chattering at lift-off and no Filippov sliding mode: a foot is in
contact or lifted by the sign of N, the switches located as events (a
hysteresis of HYST_N far below the forces, far above their rounding).

The anchors: Rust moves them at every sub-step end (Mount::reanchor: a
lifted foot's anchor to the foot; a loaded foot whose spring-only pull
|K s|, s = the foot's horizontal place − its anchor, exceeds μ N drags its
anchor radially so that |K s| = μ N). Here they are part of the state and
move continuously, the limit of that projection as the sub-step goes to 0
(Rust differs from it by the anchor's lag within one sub-step, first order
in the sub-step: over the burst the feet's normal forces at the ticks
differ by at most 1.5 N and the anchors by 0.02 mm at the profile's
sub-steps, by 0.13 N and 0.003 mm at sub-steps ten times finer):
  lifted:  ȧ = ḋ (the anchor rides with the foot; set to it at lift-off),
  sticking (|K s| < μ N):  ȧ = 0,
  slipping (|K s| = μ N):  ȧ = (u·ḋ − μ Ṅ / k) u,  u = s / |s|,
the rate that keeps |K s| = μ N (k: the feet's horizontal stiffness, the
same along x and y), Ṅ = −k_z ḋ_z − c_z d̈_z from the accelerations. Events:
sticking → slipping where |K s| reaches μ N, slipping → sticking where
u·ḋ − μ Ṅ / k falls to 0, contact → lifted where N falls to 0, lifted →
contact where it rises again (landing with s = 0, slipping at once if
|ḋ| > μ Ṅ / k); after every event, and at every restart, each foot's mode
is checked against its state (an impact's velocity jump changes N and ḋ)
and a slipping foot's anchor put back exactly on |K s| = μ N (removing the
integration's drift, as Rust's projection does).

Case: a 5-round burst from rest (the trigger held for 5 rounds), 0.6 s.
Prints per round the ignition, the peak chamber pressure (the maximum of the
dense output between ignition and exit), the muzzle velocity, the cycle to
the next ignition and the body's pitch q[4] and yaw q[5] at the muzzle exit,
and the median wall time of one run; the last line is the same as JSON.

    ags17_scipy.py [RUNS] [--method RK45|LSODA]... [--profile PATH] [--trace] [--feet]

(--profile: another ags17 profile than the bundled one, e.g. a copy with
bilateral feet or other sub-steps; the Rust side takes its path as
ags17_burst's second argument. --trace: the events of the first run on
stderr. --feet: the first run's gun every 1 ms on stderr — the time; per
foot N, |K s| / (μ N) (0 if lifted) and the anchor (x, y); the bolt's x
and ẋ, the pressure and q — the columns ags17_burst prints with
AGS17_FEET=1.)
"""
import json
import math
import os
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

PROFILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "motion-profiles",
                       "profiles", "ags17.toml")
T_END = 0.6
SHOTS = 5
RTOL = 1e-8
MAX_STEP_GAS = 1e-5     # while the gas acts: the pressure rises within ~0.5 ms
MAX_STEP_CYCLE = 5e-4   # bolt travelling or closed (tripod modes up to ~76 Hz)
OIL = {"steol-m": 1095.0, "ay": 895.0, "petroleum": 805.0}   # buffer.rs, Oil::density
SEATED, MOVING, GONE = 0, 1, 2                             # gun.rs, Seat
X, L = 6, 7                                                # gun.rs: generalised coordinates
# The state vector: q[6], q̇[6], x, ẋ, l, v, z, ω_c, p, the feet's anchors (x, y) × 3.
IX, IXD, IL, IV, IZ, IW, IP = range(12, 19)
IA = 19
NY = 25
# The anchors' rows in the feet-and-gunner displacement vector G q (12 rows).
AROWS = [0, 1, 3, 4, 6, 7]
# Absolute tolerances per component (m, rad, m/s, rad/s, 1, kg, Pa, m).
ATOL = np.array([1e-12] * 6 + [1e-10] * 6 + [1e-12, 1e-10, 1e-12, 1e-10, 1e-12, 1e-15, 1e-2]
                + [1e-12] * 6)
GUARD_NAMES = ["shot start", "burnout", "muzzle exit", "gas end", "rear stop", "closing",
               "feed end", "feed start", "recoil end", "grenade stopped", "return stalled",
               "breech open"]
# The feet's events after CycleParams::guards' 12 (foot j at + j).
LIFT, LAND, SLIP, STICK = 12, 15, 18, 21
FOOT_EVENT = {LIFT: "lifts", LAND: "lands", SLIP: "slips", STICK: "sticks"}
# The feet's modes (unilateral).
STUCK, SLIPPING, LIFTED = 0, 1, 2
# Hysteresis of the feet's switches: of N and |K s| − μ N (N), and of the
# slip rate u·ḋ − μ Ṅ / k (m/s): far below their scales (10² N, 10⁻² m/s),
# far above their rounding, so that a root just left behind is not found again.
HYST_N, HYST_V = 1e-6, 1e-9
# A slipping foot's |K s| below μ N by more than this (N) is inside the
# friction cone (an impulse raised N): it sticks; less is the integration's drift.
DRIFT_N = 1e-4
FOOT_WORD = {STUCK: "sticks", SLIPPING: "slips", LIFTED: "lifts"}


def skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def jacobian(r):
    """mount.rs jacobian: G = [1 | −[r]×], δ = u + θ × r."""
    g = np.zeros((3, 6))
    g[:, :3] = np.eye(3)
    g[:, 3:] = -skew(np.asarray(r, float))
    return g


def generalised(f, r):
    """Mount::generalised: the generalised force (F, r × F) of F at r."""
    return np.array([f[0], f[1], f[2], r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2],
                     r[0] * f[1] - r[1] * f[0]])


class Params:
    """profile.rs: the TOML tables turned into the Rust structs' values."""

    def __init__(self, path=PROFILE):
        with open(path, "rb") as fh:
            t = tomllib.load(fh)
        r, b, bo, g = t["round"], t["buffer"], t["bolt"], t["gun"]
        disc = lambda d: math.pi * 0.25 * d * d
        # InteriorParams
        self.omega = r["charge_kg"]; self.f = r["force_j_per_kg"]; self.alpha = r["covolume_m3_per_kg"]
        self.delta = r["density_kg_per_m3"]; self.chi = r["chi"]; self.lam = r["lambda"]
        self.ik = r["impulse_pa_s"]; self.k = r["adiabatic_exponent"]; self.mg = r["grenade_kg"]
        self.phi = r["secondary_work_coefficient"]; self.S = disc(r["caliber_m"])
        self.Sb = disc(r["case_base_diameter_m"]); self.ld = r["travel_m"]; self.w0 = r["chamber_m3"]
        self.p0 = r["shot_start_pa"]; self.p_ign = r["ignition_pa"]; self.pa = r["ambient_pa"]
        self.heat = r["heat_loss_per_s"]; self.printed = r["pressure_form"] == "printed"
        self.jg = r["grenade_spin_inertia_kg_m2"]; self.kappa = 2.0 * math.pi / r["twist_m"]
        # BufferParams
        self.rho = OIL[b["oil"]]; self.At = b["piston_area_m2"]
        self.a0 = b["groove_area_m2"] * b["flow_area_scale"]; self.a1 = b["hole_area_m2"] * b["flow_area_scale"]
        self.s1 = b["section1_m"]; self.s2 = b["section2_m"]
        self.k_rec = b["drag_recoil"]; self.k_ret = b["drag_return"]
        # BoltParams
        self.mb = bo["mass_kg"]; self.stroke = bo["stroke_m"]; self.F0 = bo["spring_preload_n"]
        self.c = bo["spring_rate_n_per_m"]; self.e_r = bo["rear_restitution"]
        self.e_f = bo["front_restitution"]; self.mu = bo["friction_n"]
        self.feed0 = bo["feed_start_m"]; self.feed1 = bo["feed_end_m"]; self.feed_n = bo["feed_n"]
        self.delay = bo["firing_delay_s"]; self.breech = bo["breech_open_m"]
        self.p_end = bo["after_effect_end_pa"]; self.closed_speed = bo["closed_speed_m_s"]
        # GunGeometry and the mount
        eps = math.radians(g["elevation_deg"])
        self.e = np.array([math.cos(eps), 0.0, math.sin(eps)])
        self.rot = np.concatenate([np.zeros(3), self.e])
        self.g_along = g["gravity_m_per_s2"] * math.sin(eps)
        self.box_rounds = g["box_rounds"]
        self.Gb, self.Gg, self.Gbox = (jacobian(g[k]) for k in ("bolt_at_m", "grenade_at_m", "box_at_m"))
        self.m_body = np.diag([g["mass_kg"]] * 3 + list(g["inertia_kg_m2"]))
        gr, gu = t["ground"], t["gunner"]
        feet = t["tripod"]["feet_at_m"]
        self.unilateral = t["tripod"]["contact"] == "unilateral"
        kf = [gr["horizontal_stiffness_n_per_m"]] * 2 + [gr["vertical_stiffness_n_per_m"]]
        cf = [gr["horizontal_damping_n_s_per_m"]] * 2 + [gr["vertical_damping_n_s_per_m"]]
        self.Gall = np.vstack([jacobian(f) for f in feet] + [jacobian(gu["at_m"])])
        self.Kall = np.array(kf * 3 + list(gu["stiffness_n_per_m"]))
        self.Call = np.array(cf * 3 + list(gu["damping_n_s_per_m"]))
        # The feet's vertical rows (their normal force's spring and damper).
        self.Gz = self.Gall[[2, 5, 8], :]
        self.kz, self.cz = kf[2], cf[2]
        self.mu_f = gr["friction_coefficient"]
        self.kh = kf[0]
        # Mount::preloads with Ags17Profile::carried (Mount::carrying): the
        # feet's static normal forces carry the body, the closed bolt, the
        # chambered grenade and the box's other rounds at their places.
        a = np.zeros((3, 3))
        for fp in feet:
            v = np.array([1.0, fp[1], -fp[0]])
            a += kf[2] * np.outer(v, v)
        gr_ = g["gravity_m_per_s2"]
        carried = [(bo["mass_kg"], g["bolt_at_m"]), (r["grenade_kg"], g["grenade_at_m"]),
                   (r["grenade_kg"] * max(self.box_rounds - 1, 0), g["box_at_m"])]
        load = np.array([-g["mass_kg"] * gr_, 0.0, 0.0])
        for m_, at in carried:
            load += np.array([-m_ * gr_, -m_ * gr_ * at[1], m_ * gr_ * at[0]])
        sol = np.linalg.solve(a, load)
        self.n0 = np.array([-kf[2] * (sol[0] + sol[1] * fp[1] - sol[2] * fp[0]) for fp in feet])
        assert (self.n0 >= 0).all()
        # Gun::lift: the weight gone since loading, as lifting generalised
        # forces (a round out of the box; the grenade out of the muzzle).
        self.lift_box = generalised([0.0, 0.0, r["grenade_kg"] * gr_], g["box_at_m"])
        self.lift_grenade = generalised([0.0, 0.0, r["grenade_kg"] * gr_], g["grenade_at_m"])
        # Gun::new: the muzzle jet's generalised force per pascal, −S G_gᵀ e.
        self.thrust = generalised(-self.S * self.e, g["grenade_at_m"])
        # The feet's horizontal rows of G (for the anchors).
        self.Gh = [self.Gall[3 * j:3 * j + 2] for j in range(3)]
        # Gun::new: M⁻¹ per configuration.
        self.minv = {(n, op, s): np.linalg.inv(self.mass(op, s, n))
                     for n in range(self.box_rounds + 1) for op in (False, True)
                     for s in (SEATED, MOVING, GONE)}

    def mass(self, open_, seat, n):
        """Gun::mass."""
        m = np.zeros((8, 8))
        qq = self.m_body + self.mb * self.Gb.T @ self.Gb + n * self.mg * self.Gbox.T @ self.Gbox
        if seat != GONE:
            qq = qq + self.mg * self.Gg.T @ self.Gg + self.jg * np.outer(self.rot, self.rot)
        m[:6, :6] = qq
        qx = -self.mb * self.Gb.T @ self.e
        m[:6, X] = qx; m[X, :6] = qx; m[X, X] = self.mb
        if seat != GONE:
            ql = self.mg * self.Gg.T @ self.e + self.jg * self.kappa * self.rot
            m[:6, L] = ql; m[L, :6] = ql; m[L, L] = self.phi * self.mg + self.jg * self.kappa ** 2
        for i in [i for i, rem in ((X, not open_), (L, seat != MOVING)) if rem]:
            m[i, :] = 0.0; m[:, i] = 0.0; m[i, i] = 1.0
        return m

    # ---- ballistics.rs ----
    def psi(self, z):
        z = min(max(z, 0.0), 1.0)
        return self.chi * z * (1.0 + self.lam * z)

    def free_volume(self, z, gk, l, x, exited):
        travel = self.ld if exited else l
        return (self.w0 - self.omega * (1.0 - self.psi(z)) / self.delta - self.alpha * gk
                + self.S * travel + self.Sb * max(x, 0.0))

    def ignition(self):
        """InteriorParams::ignition: (z, ω_c, p)."""
        w = self.w0 - self.omega / self.delta
        psi = self.p_ign * w / (self.omega * (self.f + self.p_ign * (self.alpha - 1.0 / self.delta)))
        psi = min(max(psi, 0.0), 1.0)
        if abs(self.lam) < 1e-12:
            z = psi / self.chi
        else:
            a, b = self.chi * self.lam, self.chi
            z = (-b + math.sqrt(max(b * b + 4.0 * a * psi, 0.0))) / (2.0 * a)
        z = min(max(z, 0.0), 1.0)
        gk = self.omega * self.psi(z)
        return z, gk, self.f * gk / self.free_volume(z, gk, 0.0, 0.0, False)

    def outflow(self, p, gk, w, exited):
        if not exited or p <= self.pa or gk <= 0.0:
            return 0.0
        k = self.k
        rt = p * w / gk
        r = self.pa / p
        rho = p / rt
        if r <= (2.0 / (k + 1.0)) ** (k / (k - 1.0)):
            return self.S * rho * math.sqrt(k * rt) * (2.0 / (k + 1.0)) ** ((k + 1.0) / (2.0 * (k - 1.0)))
        return self.S * rho * math.sqrt(2.0 * k / (k - 1.0) * rt * (r ** (2.0 / k) - r ** ((k + 1.0) / k)))

    def gas_rates(self, z, gk, p, v, l, x, xd, moving, exited, burnt):
        """InteriorParams::rates (a_axis = 0, as Gun::rates calls it): ż, ω̇_c, ṗ."""
        w = self.free_volume(z, gk, l, x, exited)
        zd = 0.0 if burnt else p / self.ik
        burn = self.omega * self.chi * (1.0 + 2.0 * self.lam * max(z, 0.0)) * zd
        out = self.outflow(p, gk, w, exited)
        vb = v if (moving and not exited) else 0.0
        if not (x > 0.0 or xd > 0.0):
            xd = 0.0
        swept = self.S * vb + self.Sb * xd
        k = self.k
        vol_burn = burn * (1.0 / self.delta - self.alpha)
        heat = self.heat * w * p
        rt = p * w / gk if gk > 0.0 else 0.0
        if self.printed:
            num = self.f * burn - k * p * (vol_burn + swept) - heat - k * rt * out
        else:
            num = (self.f * burn - p * vol_burn - k * p * swept - self.alpha * p * out - heat
                   - k * rt * out)
        return zd, burn - out, num / w

    # ---- buffer.rs ----
    def buffer_force(self, x, v):
        if x <= self.s1:
            ga = self.a0
        else:
            ga = self.a0 * min(max(self.s1 + self.s2 - x, 0.0), self.s2) / self.s2
        a = ga + self.a1
        k = self.k_rec if v >= 0.0 else self.k_ret
        return -math.copysign(1.0, v) * k * 0.5 * self.rho * self.At ** 3 / (a * a) * v * v

    # ---- cycle.rs ----
    def bolt_force(self, x, xd, p, gas_on, returning, in_feed):
        """CycleParams::bolt_force with a_axis = 0; in_feed is the segment's mode
        (the feed's ends are events)."""
        gas = p * self.Sb if gas_on else 0.0
        spring = self.F0 + self.c * x
        if returning:
            feed, friction = (self.feed_n if in_feed else 0.0), self.mu
        else:
            feed, friction = 0.0, -self.mu
        return gas - spring + self.buffer_force(x, xd) + feed + friction

    # ---- mount.rs ----
    def normal(self, y):
        """N = n0 + f_z of each foot (> 0: pressed on the ground; Mount::joint_force)."""
        return self.n0 - self.kz * (self.Gz @ y[0:6]) - self.cz * (self.Gz @ y[6:12])

    def stretch(self, y, j):
        """s: foot j's horizontal place less its anchor, m."""
        return self.Gh[j] @ y[0:6] - y[IA + 2 * j:IA + 2 * j + 2]




class State:
    """The discrete part of GunState and Ags17State (the continuous part,
    the anchors included, is y)."""

    def __init__(self, p):
        self.closed = True; self.gas_on = False
        self.moving = False; self.exited = False; self.burnt = False
        self.returning = False; self.jammed = False; self.in_feed = False
        self.armed_feed = [False, False]
        self.seat = SEATED; self.in_box = p.box_rounds - 1
        self.travel = 0.0             # CycleState::travel_m: the bolt's longest travel since ignition
        self.foot = [STUCK] * 3
        self.fire_at = -math.inf      # closed since −∞: the first round fires at once
        self.trigger = 0; self.stopped = False; self.ignited_at = 0.0; self.stoppage = None

    def bolt_free(self):
        return not self.closed and (not self.jammed or self.gas_on)


class Sim:
    def __init__(self, p, method, trace=False, feet=False):
        self.p, self.method, self.trace, self.feet = p, method, trace, feet
        self.nfev = 0
        self.segments = 0
        self.next_sample = 1

    def minv(self, s):
        return self.p.minv[(min(s.in_box, self.p.box_rounds), s.bolt_free(), s.seat)]

    def dynamics(self, s, foot=None):
        """Gun::rates for the configuration of `s` (the feet's modes `foot`
        if given): (rhs(t, y), accel(y) -> Q̈)."""
        p = self.p
        minv = self.minv(s)
        foot = list(s.foot if foot is None else foot)
        uni = p.unilateral
        lifted = [j for j in range(3) if uni and foot[j] == LIFTED]
        loaded = [j for j in range(3) if uni and foot[j] != LIFTED]
        slipping = [j for j in range(3) if uni and foot[j] == SLIPPING]
        free, gas_on, moving, exited, burnt = s.bolt_free(), s.gas_on, s.moving, s.exited, s.burnt
        returning, in_feed, seat_moving = s.returning, s.in_feed, s.seat == MOVING
        G, GT, K, C, n0, mu = p.Gall, p.Gall.T, p.Kall, p.Call, p.n0, p.mu_f
        # Gun::rates: the weight gone since loading lifts the body.
        lift = max(p.box_rounds - 1 - s.in_box, 0) * p.lift_box
        if s.seat == GONE:
            lift = lift + p.lift_grenade
        # After the exit the gas leaves through the muzzle: the jet pushes
        # the body back by p S (Gun::rates, the thrust).
        jet = p.thrust if (gas_on and s.seat == GONE) else None
        # The bolt pressed into a stop rides with the body: M⁻¹ of the
        # configuration with the bolt locked.
        minv_locked = p.minv[(min(s.in_box, p.box_rounds), False, s.seat)]
        fb = np.zeros(8)
        anchor = np.zeros(12)
        sim = self

        def accel(y):
            q, qd = y[0:6], y[6:12]
            anchor[AROWS] = y[IA:IA + 6]
            # Mount::joint_force: springs from the anchors, dampers.
            f = -K * (G @ q - anchor) - C * (G @ qd)
            for j in lifted:
                f[3 * j] = 0.0; f[3 * j + 1] = 0.0; f[3 * j + 2] = -n0[j]
            for j in loaded:
                # Coulomb: the horizontal force at most μ N (N held ≥ 0:
                # within the lift's hysteresis N may be a hair below 0).
                lim = mu * max(n0[j] + f[3 * j + 2], 0.0)
                h = math.hypot(f[3 * j], f[3 * j + 1])
                if h > lim:
                    c = lim / h
                    f[3 * j] *= c; f[3 * j + 1] *= c
            x, xd, pr = y[IX], y[IXD], y[IP]
            fb[:6] = GT @ f + lift
            if jet is not None:
                fb[:6] += jet * pr
            fb[X] = p.bolt_force(x, xd, pr, gas_on, returning, in_feed) + p.mb * p.g_along if free else 0.0
            fb[L] = pr * p.S - p.mg * p.g_along if seat_moving else 0.0
            qdd = minv @ fb
            if free and ((x <= 0.0 and xd <= 0.0 and qdd[X] < 0.0)
                         or (x >= p.stroke and xd >= 0.0 and qdd[X] > 0.0)):
                fb[X] = 0.0
                qdd = minv_locked @ fb
                qdd[X] = 0.0
            return qdd

        def rhs(t, y):
            sim.nfev += 1
            qdd = accel(y)
            dy = np.zeros(NY)
            dy[0:6] = y[6:12]
            dy[6:12] = qdd[:6]
            dy[IX] = y[IXD]; dy[IXD] = qdd[X]; dy[IL] = y[IV]; dy[IV] = qdd[L]
            if gas_on:
                dy[IZ], dy[IW], dy[IP] = p.gas_rates(y[IZ], y[IW], y[IP], y[IV], y[IL], y[IX],
                                                     y[IXD], moving, exited, burnt)
            # The anchors (the limit of Mount::reanchor at every sub-step end).
            for j in lifted:
                dy[IA + 2 * j:IA + 2 * j + 2] = p.Gh[j] @ y[6:12]
            for j in slipping:
                r, u = sim.slip_rate(y, qdd, j)
                dy[IA + 2 * j:IA + 2 * j + 2] = r * u
            return dy
        return rhs, accel

    def slip_rate(self, y, qdd, j):
        """(u·ḋ − μ Ṅ / k, u) of foot j: the rate its anchor must follow at
        along u = s / |s| to keep |K s| = μ N (u along ḋ where s = 0)."""
        p = self.p
        dh = p.Gh[j] @ y[6:12]
        st = p.stretch(y, j)
        ns = math.hypot(st[0], st[1])
        if ns > 1e-15:
            u = st / ns
        else:
            nd = math.hypot(dh[0], dh[1])
            u = dh / nd if nd > 0.0 else np.zeros(2)
        ndot = -p.kz * (p.Gz[j] @ y[6:12]) - p.cz * (p.Gz[j] @ qdd[:6])
        return float(u @ dh) - p.mu_f * ndot / p.kh, u

    def guards_for(self, s, accel):
        """CycleParams::guards (the active ones) and the feet's switches, as
        terminal events: (index, fn)."""
        p = self.p
        on, g = s.gas_on, []
        if not s.closed:
            if on and not s.moving:
                g.append((0, lambda t, y: y[IP] - p.p0))
            if on and not s.burnt:
                g.append((1, lambda t, y: y[IZ] - 1.0))
            if on and s.moving and not s.exited:
                g.append((2, lambda t, y: y[IL] - p.ld))
            if on and s.exited:
                g.append((3, lambda t, y: p.p_end - y[IP]))
            g.append((4, lambda t, y: y[IX] - p.stroke))
            g.append((5, lambda t, y: -y[IX]))
            # The feed's ends (always active in Rust; crossed only on the
            # return stroke, once each: armed when it starts above them).
            if s.returning and s.armed_feed[0]:
                g.append((6, lambda t, y: p.feed1 - y[IX]))
            if s.returning and s.armed_feed[1]:
                g.append((7, lambda t, y: p.feed0 - y[IX]))
            if not s.returning and not s.jammed:
                g.append((8, lambda t, y: -y[IXD]))
            if on and s.moving and not s.exited:
                g.append((9, lambda t, y: -y[IV]))
            if s.returning and not on and not s.jammed:
                g.append((10, lambda t, y: y[IXD]))
            if on and not s.exited:
                g.append((11, lambda t, y: y[IX] - p.breech))
        if p.unilateral:
            for j in range(3):
                n = lambda y, j=j: p.n0[j] - p.kz * (p.Gz[j] @ y[0:6]) - p.cz * (p.Gz[j] @ y[6:12])
                if s.foot[j] == LIFTED:
                    g.append((LAND + j, lambda t, y, n=n: n(y) - HYST_N))
                    continue
                g.append((LIFT + j, lambda t, y, n=n: -n(y) - HYST_N))
                if s.foot[j] == STUCK:
                    def pull(t, y, j=j, n=n):
                        st = p.stretch(y, j)
                        return p.kh * math.hypot(st[0], st[1]) - p.mu_f * n(y) - HYST_N
                    g.append((SLIP + j, pull))
                else:
                    g.append((STICK + j, lambda t, y, j=j: -self.slip_rate(y, accel(y), j)[0] - HYST_V))
        for _, fn in g:
            fn.terminal = True
            fn.direction = 1.0
        return g

    def integrate(self, s, t0, t1, y, dense):
        rhs, accel = self.dynamics(s)
        events = self.guards_for(s, accel)
        max_step = MAX_STEP_GAS if s.gas_on else MAX_STEP_CYCLE
        sol = solve_ivp(rhs, (t0, t1), y, method=self.method, rtol=RTOL, atol=ATOL,
                        max_step=max_step, events=[fn for _, fn in events] or None,
                        dense_output=dense or self.feet)
        if sol.status < 0:
            raise RuntimeError(f"{self.method}: {sol.message} at t={t0}")
        self.segments += 1
        hit = None
        if sol.status == 1:
            t_hit = sol.t[-1]
            for i, te in enumerate(sol.t_events):
                if len(te) and te[-1] == t_hit:
                    hit = events[i][0]
                    break
        if self.feet:
            self.sample_feet(sol, t0, sol.t[-1])
        return sol, hit

    def sample_feet(self, sol, t0, t1):
        """The --feet columns (ags17_burst's AGS17_FEET=1) at the 1 ms ticks in (t0, t1]."""
        p = self.p
        while self.next_sample * 1e-3 <= t1 + 1e-15:
            t = self.next_sample * 1e-3
            self.next_sample += 1
            if t <= t0:
                continue
            y = sol.sol(t)
            n = p.normal(y)
            line = f"{t:.4f}"
            for j in range(3):
                st = p.stretch(y, j)
                pull = p.kh * math.hypot(st[0], st[1]) / (p.mu_f * max(n[j], 1e-300))
                pull = pull if n[j] > 0.0 else 0.0
                line += f"  {n[j]:9.3f} {pull:7.4f} {y[IA + 2 * j]:+.4e} {y[IA + 2 * j + 1]:+.4e}"
            line += f" X {y[IX]:.6e} XD {y[IXD]:.6e} P {y[IP]:.6e} q"
            line += "".join(f" {v:+.6e}" for v in y[0:6])
            print(line, file=sys.stderr)

    def impact(self, s, y, e):
        """Gun::impact: ẋ⁺ = −e ẋ⁻, the impulse through M⁻¹."""
        self.impulse(s, y, X, e)

    def impulse(self, s, y, k, e):
        """Gun::impulse on coordinate k (X or L): its velocity reversed times
        e, the body taking the blow through M⁻¹ (momentum kept)."""
        minv = self.minv(s)
        v = y[IXD] if k == X else y[IV]
        lam = -(1.0 + e) * v / minv[k, k]
        dv = minv[:, k] * lam
        y[6:12] += dv[:6]
        if s.bolt_free():
            y[IXD] += dv[X]
        if s.seat == MOVING:
            y[IV] += dv[L]

    def jam(self, s, y):
        """Gun::jam: a named failure, the grenade (if moving) and the bolt
        brought to rest against the body by plastic impulses, the gas
        ended, the automatic jammed."""
        if s.seat == MOVING:
            self.impulse(s, y, L, 0.0)
            y[IV] = 0.0
        if s.bolt_free():
            self.impulse(s, y, X, 0.0)
            y[IXD] = 0.0
        s.gas_on = False; s.moving = False; s.seat = SEATED; s.jammed = True

    def chamber(self, s, y):
        """Gun::chamber: the box's next round to the chamber, M Q̇ kept."""
        if s.in_box == 0:
            s.seat = GONE
            return
        vel = np.concatenate([y[6:12], [y[IXD], y[IV]]])
        mom = self.p.mass(False, GONE, s.in_box) @ vel
        s.in_box -= 1
        s.seat = SEATED
        y[6:12] = (self.minv(s) @ mom)[:6]

    def start_return(self, s, y):
        s.returning = True
        x = y[IX]
        s.in_feed = self.p.feed0 < x < self.p.feed1
        s.armed_feed = [self.p.feed1 - x < 0.0, self.p.feed0 - x < 0.0]

    def turned(self, s, y):
        """Gun::turned: the bolt, turned with the gas gone, returns only if it can."""
        p = self.p
        if s.gas_on or abs(y[IXD]) > 0.0:
            return False
        x = y[IX]
        at_rest = p.bolt_force(x, 0.0, 0.0, False, True, p.feed0 < x < p.feed1) + p.mb * p.g_along
        if at_rest < 0.0:
            return False
        s.jammed = True
        return True

    # ---- the feet's modes (Mount::joint_force's rule, Mount::reanchor's limit) ----
    def anchor_here(self, y, j):
        """Foot j's anchor to where the foot is (s = 0)."""
        y[IA + 2 * j:IA + 2 * j + 2] = self.p.Gh[j] @ y[0:6]

    def onto_limit(self, y, j):
        """Foot j's anchor moved radially so that |K s| = μ N (Mount::reanchor)."""
        p = self.p
        st = p.stretch(y, j)
        pull = p.kh * math.hypot(st[0], st[1])
        if pull > 0.0:
            keep = p.mu_f * max(p.normal(y)[j], 0.0) / pull
            y[IA + 2 * j:IA + 2 * j + 2] = p.Gh[j] @ y[0:6] - st * keep

    def rate_now(self, s, y, j):
        """Foot j's slip rate with the feet as they are now."""
        return self.slip_rate(y, self.dynamics(s)[1](y), j)[0]

    def settle_feet(self, s, y, note, t):
        """Each foot's mode checked against the state (at every restart:
        an impulse changes N and ḋ, a force's jump Ṅ): a loaded foot with
        N below 0 lifts (its anchor to it); a lifted one with N above 0
        lands (s = 0, slipping if |ḋ| > μ Ṅ / k); a sticking foot pulled
        beyond μ N slips (onto the limit), a slipping one well inside it
        sticks, a slipping one's anchor back onto the limit exactly, and
        slipping where its rate is negative sticks. The thresholds are the
        events' hysteresis, so that an event just handled is not undone."""
        p = self.p
        if not p.unilateral:
            return
        for _ in range(10):
            changed = False
            for j in range(3):
                n = p.normal(y)[j]
                mode = s.foot[j]
                if mode != LIFTED and n <= -HYST_N:
                    s.foot[j] = LIFTED
                    self.anchor_here(y, j)
                elif mode == LIFTED and n >= HYST_N:
                    self.anchor_here(y, j)
                    s.foot[j] = STUCK
                    s.foot[j] = SLIPPING if self.rate_now(s, y, j) > 0.0 else STUCK
                elif mode != LIFTED:
                    st = p.stretch(y, j)
                    over = p.kh * math.hypot(st[0], st[1]) - p.mu_f * max(n, 0.0)
                    if mode == SLIPPING and over < -DRIFT_N:
                        s.foot[j] = STUCK
                    elif mode == SLIPPING or over >= HYST_N:
                        self.onto_limit(y, j)
                        r = self.rate_now(s, y, j)
                        if mode == STUCK and r > 0.0:
                            s.foot[j] = SLIPPING
                        elif mode == SLIPPING and r <= -HYST_V:
                            s.foot[j] = STUCK
                if s.foot[j] != mode:
                    changed = True
                    note(f"foot {j + 1} {FOOT_WORD[s.foot[j]]} (restart)", t)
            if not changed:
                return

    # ---- the burst ----
    def run(self, shots=SHOTS, t_end=T_END):
        p = self.p
        s = State(p)
        s.trigger = shots
        y = np.zeros(NY)
        t = 0.0
        rounds, shot_sols, events_seen = [], [], []

        def note(name, t):
            events_seen.append((t, name))
            if self.trace:
                print(f"  {t:.7f} s  {name}", file=sys.stderr)

        for _ in range(100000):
            if t >= t_end:
                break
            can_fire = (s.closed and s.trigger > 0 and not s.stopped and not s.gas_on
                        and not s.jammed and s.seat == SEATED)
            if can_fire and t >= s.fire_at:
                # Ignition (Gun::advance, closed branch).
                z, gk, pr = p.ignition()
                y[IZ], y[IW], y[IP], y[IV], y[IL] = z, gk, pr, 0.0, 0.0
                s.moving = s.exited = s.burnt = False
                s.gas_on, s.closed, s.returning = True, False, False
                s.ignited_at = t
                s.travel = 0.0
                s.trigger -= 1
                s.armed_feed = [False, False]; s.in_feed = False
                rounds.append({"round": len(rounds) + 1, "ignition_s": t})
                shot_sols = []
                note("ignition", t)
                continue
            # The closed gun on its tripod until the next ignition, or the
            # automatic with its guards.
            self.settle_feet(s, y, note, t)
            t_stop = min(s.fire_at, t_end) if can_fire else t_end
            shot = s.gas_on and not s.exited
            sol, hit = self.integrate(s, t, t_stop, y, shot)
            if shot:
                shot_sols.append((sol.t, sol.y[IP], sol.sol))
            t = sol.t[-1]
            y = sol.y[:, -1].copy()
            # The bolt's longest travel (Rust: at sub-step ends; its maximum
            # is an event here: the recoil's end or the rear stop).
            s.travel = max(s.travel, y[IX])
            if hit is not None:
                self.handle(s, y, t, hit, rounds, shot_sols, note)
                if s.stoppage is not None and not s.stopped:
                    s.stopped = True; s.trigger = 0
                    note(f"stoppage: {s.stoppage[0]}", t)
        else:
            raise RuntimeError("too many segments")
        for i, r in enumerate(rounds):
            r["cycle_s"] = rounds[i + 1]["ignition_s"] - r["ignition_s"] if i + 1 < len(rounds) else None
        return {"rounds": rounds, "stoppage": s.stoppage, "events": events_seen}

    def handle(self, s, y, t, hit, rounds, shot_sols, note):
        """The state after event `hit` (Gun::advance's match; the feet's)."""
        p = self.p
        if hit >= LIFT:
            j = (hit - LIFT) % 3
            kind = LIFT + 3 * ((hit - LIFT) // 3)
            if kind == LIFT:
                s.foot[j] = LIFTED
                self.anchor_here(y, j)
            elif kind == LAND:
                self.anchor_here(y, j)
                s.foot[j] = STUCK
                s.foot[j] = SLIPPING if self.rate_now(s, y, j) > 0.0 else STUCK
            elif kind == SLIP:
                self.onto_limit(y, j)
                s.foot[j] = SLIPPING
            else:
                self.onto_limit(y, j)
                s.foot[j] = STUCK
            note(f"foot {j + 1} {FOOT_EVENT[kind]}"
                 + (f", {FOOT_WORD[s.foot[j]]}" if kind == LAND else ""), t)
            return
        stoppage = None
        note(GUARD_NAMES[hit], t)
        if hit == 0:
            s.moving = True; s.seat = MOVING
        elif hit == 1:
            y[IZ] = 1.0; s.burnt = True
            if not s.moving:
                self.jam(s, y); stoppage = ("grenade stuck", t)
        elif hit == 2:
            s.exited = True; y[IL] = p.ld; s.seat = GONE
            r = rounds[-1]
            r["exit_s"] = t
            r["muzzle_m_s"] = y[IV]
            r["pitch_mrad"] = y[4] * 1e3
            r["yaw_mrad"] = y[5] * 1e3
            r["peak_mpa"] = peak_pressure(shot_sols, r["ignition_s"], t) * 1e-6
        elif hit == 3:
            s.gas_on = False
        elif hit == 4:
            y[IX] = p.stroke
            self.impact(s, y, p.e_r)
            self.start_return(s, y)
            if self.turned(s, y):
                stoppage = ("bolt stalled", t)
        elif hit == 5:
            y[IX] = 0.0
            self.impact(s, y, p.e_f)
            if abs(y[IXD]) < p.closed_speed:
                self.impact(s, y, 0.0)
                y[IXD] = 0.0
                s.closed = True; s.fire_at = t + p.delay
                y[IZ] = y[IW] = y[IP] = y[IV] = y[IL] = 0.0
                s.gas_on = s.moving = s.exited = s.burnt = False
                if s.travel < p.feed1:
                    # A short recoil: no round fed, a stoppage.
                    s.jammed = True; s.seat = GONE
                    stoppage = ("short recoil", t)
                else:
                    self.chamber(s, y)
                note("closed", t)
            else:
                s.returning = False     # it rebounds: a recoil again
        elif hit == 6:
            s.in_feed = True; s.armed_feed[0] = False
        elif hit == 7:
            s.in_feed = False; s.armed_feed[1] = False
        elif hit == 8:
            y[IXD] = 0.0
            self.start_return(s, y)
            if self.turned(s, y):
                stoppage = ("bolt stalled", t)
        elif hit == 9:
            self.jam(s, y)
            stoppage = ("grenade stuck", t)
        elif hit == 10:
            self.impact(s, y, 0.0)
            y[IXD] = 0.0; s.jammed = True
            stoppage = ("bolt stalled", t)
        elif hit == 11:
            self.jam(s, y)
            stoppage = ("grenade stuck", t)
        if stoppage is not None and s.stoppage is None:
            s.stoppage = stoppage


def peak_pressure(sols, t0, t1):
    """The largest p between ignition and exit: the solver's step ends give
    the step holding the peak; the dense output is sampled on 1000 points
    over the steps either side of it, then on 1000 around its maximum
    (Rust locates the peak as an event: ṗ = 0)."""
    best = (-math.inf, None, 0.0, 0.0)
    for ts, ps, f in sols:
        i = int(np.argmax(ps))
        if ps[i] > best[0]:
            best = (ps[i], f, ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)])
    p, f, a, b = best
    for _ in range(2):
        tt = np.linspace(max(a, t0), min(b, t1), 1001)
        pp = f(tt)[IP]
        i = int(np.argmax(pp))
        p = max(p, float(pp[i]))
        a, b = tt[max(i - 1, 0)], tt[min(i + 1, len(tt) - 1)]
    return p


def table(name, res, wall, runs, nfev, segments):
    print(f"scipy solve_ivp {name}: {SHOTS}-round burst from rest, {T_END} s, rtol {RTOL:g}, "
          f"max_step {MAX_STEP_GAS * 1e6:g} µs (gas) / {MAX_STEP_CYCLE * 1e3:g} ms, {nfev} rhs calls, "
          f"{segments} segments")
    print(f"{'round':>5} {'ignition s':>12} {'exit s':>12} {'peak MPa':>10} {'v0 m/s':>10} "
          f"{'cycle s':>11} {'pitch mrad':>11} {'yaw mrad':>11}")
    for r in res["rounds"]:
        c = "-" if r["cycle_s"] is None else f"{r['cycle_s']:.7f}"
        print(f"{r['round']:>5} {r['ignition_s']:>12.7f} {r.get('exit_s', math.nan):>12.7f} "
              f"{r.get('peak_mpa', math.nan):>10.4f} {r.get('muzzle_m_s', math.nan):>10.4f} {c:>11} "
              f"{r.get('pitch_mrad', math.nan):>11.5f} {r.get('yaw_mrad', math.nan):>11.5f}")
    if res["stoppage"]:
        print(f"stoppage: {res['stoppage'][0]} at {res['stoppage'][1]:.7f} s")
    print(f"median wall time of one run: {wall * 1e3:.1f} ms ({runs} runs)")


def main(argv):
    runs, methods, trace, feet, profile = 1, [], False, False, PROFILE
    it = iter(argv)
    for a in it:
        if a == "--method":
            methods.append(next(it))
        elif a == "--profile":
            profile = next(it)
        elif a == "--trace":
            trace = True
        elif a == "--feet":
            feet = True
        else:
            runs = max(int(a), 1)
    methods = methods or ["RK45", "LSODA"]
    out = {"side": "scipy", "runs": runs, "rtol": RTOL, "max_step_gas_s": MAX_STEP_GAS,
           "max_step_cycle_s": MAX_STEP_CYCLE, "methods": {}}
    for m in methods:
        times, res, nfev, segments = [], None, 0, 0
        for _ in range(runs):
            t0 = time.perf_counter()
            first = res is None
            # The profile read and M⁻¹ built inside the run.
            sim = Sim(Params(profile), m, trace and first, feet and first)
            res = sim.run()
            times.append(time.perf_counter() - t0)
            nfev, segments = sim.nfev, sim.segments
        times.sort()
        wall = times[len(times) // 2]
        table(m, res, wall, runs, nfev, segments)
        out["methods"][m] = {"median_s": wall, "min_s": times[0], "nfev": nfev, "segments": segments,
                             "stoppage": res["stoppage"], "rounds": res["rounds"],
                             "events": [(t, n) for t, n in res["events"]]}
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
