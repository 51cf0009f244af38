#!/usr/bin/env bash
# One WW-4 launch (the bundled ww4 profile: standing carrier, passive mounts,
# the guide reading of the thrust; the first rocket ignited at 0.05 s, the
# launcher followed to 1.5 s, the rocket flown to impact) on launchsim's
# model (motion-profiles/examples/ww4_launch.rs: the Ww4Model's RK4
# sub-steps, release and exit located inside them; the flight of
# motion_profiles::flight_of, RK4 at 5 ms: ww4::flight::STEP_S) against its SciPy twin
# (bench/ww4_scipy.py: the same equations written from the Lagrangian and
# the same parameters read from the same TOML, solve_ivp RK45 and LSODA,
# rtol 1e-8, release, exit, a stop on the guide and the impact as terminal
# events, the thrust's corners as segment ends; no max_step: no input is
# narrower than the steps, the 10 ms rise being a segment of its own), side
# by side in one run: the exit (time, time on the guide, speed relative to
# the guide and in the earth frame, elevation change from the laid
# elevation, pitch rate, height), the platform's heave y, the guide's angle
# b on its joint and the guide's elevation change a + b at 0.1, 0.2, 0.5
# and 1.0 s and their peaks (launchsim: the largest magnitude at its 1 ms
# ticks; the twin: located on its dense output), the flight (range,
# deviation, time of flight, apex), with their relative differences, the
# wall times of one run (median; launch + flight, and each part) and their
# ratios.
#
# Exits 1 if a compared value differs by more than 1 % or a speed-up (launch
# + flight) is below 100x. "1 %" is |Δ| ≤ 1 % of max(|twin's value|,
# floor): the angles are compared as their changes from the laid elevation
# (the exit elevation as α − ε; b and a + b are changes already), so the
# laid 10° does not hide a difference in the motion; the floors (below
# every compared magnitude of the bundled case, so they only keep a value
# passing through zero from failing on nothing): heave 0.01 mm, angles
# 0.01 mrad, pitch rate 0.001 rad/s, deviation 0.01 m. The peaks' times
# are shown, not compared (launchsim's are at tick resolution).
#   bench/ww4-vs-scipy.sh [RUST_RUNS [SCIPY_RUNS]]     (defaults 20, 3)
set -euo pipefail
cd "$(dirname "$0")/.."
rust_runs=${1:-20}
scipy_runs=${2:-3}
scripts/python-env
.venv/bin/python -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
  || { echo "bench/ww4_scipy.py needs Python 3.11 or later (tomllib) in .venv" >&2; exit 2; }
.venv/bin/python -c "import scipy" 2>/dev/null || .venv/bin/pip install -q --disable-pip-version-check scipy
cargo build --release --locked --quiet -p motion-profiles --example ww4_launch
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
target/release/examples/ww4_launch "$rust_runs" > "$tmp/rust"
.venv/bin/python bench/ww4_scipy.py "$scipy_runs" > "$tmp/scipy"
head -1 "$tmp/rust"
grep '^scipy solve_ivp' "$tmp/scipy"
.venv/bin/python - "$tmp/rust" "$tmp/scipy" <<'PY'
import json, sys
rust = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
scipy = json.loads(open(sys.argv[2]).read().strip().splitlines()[-1])
methods = list(scipy["methods"])
R = rust["values"]
S = {m: scipy["methods"][m]["values"] for m in methods}
# (label, key, floor of the reference's magnitude; None: shown, not compared)
FLOOR = {"mm": 0.01, "mrad": 0.01}
rows = [("exit time s", "exit_s", 0.0), ("time on guide s", "on_guide_s", 0.0),
        ("exit speed rel. m/s", "exit_speed_m_s", 0.0),
        ("exit speed earth m/s", "exit_abs_speed_m_s", 0.0),
        ("exit α−ε mrad", "exit_elev_mrad", FLOOR["mrad"]),
        ("exit pitch rate rad/s", "exit_pitch_rate_rad_s", 0.001),
        ("exit height m", "exit_height_m", 0.0)]
for ts in ("0.1", "0.2", "0.5", "1"):
    rows += [(f"y @ {ts} s mm", f"heave_mm@{ts}", FLOOR["mm"]),
             (f"b @ {ts} s mrad", f"guide_mrad@{ts}", FLOOR["mrad"]),
             (f"a+b @ {ts} s mrad", f"elev_mrad@{ts}", FLOOR["mrad"])]
rows += [("y peak mm", "heave_peak_mm", FLOOR["mm"]), ("  at s", "heave_peak_s", None),
         ("b peak mrad", "guide_peak_mrad", FLOOR["mrad"]), ("  at s", "guide_peak_s", None),
         ("a+b peak mrad", "elev_peak_mrad", FLOOR["mrad"]), ("  at s", "elev_peak_s", None),
         ("range m", "range_m", 0.0), ("deviation m", "deviation_m", 0.01),
         ("time of flight s", "flight_s", 0.0), ("apex m", "apex_m", 0.0)]
head = f"{'':<22} {'launchsim':>15}"
for m in methods:
    head += f" {m:>15} {'Δ ' + m:>11}"
print(head)
ok = True
worst = {m: (0.0, "") for m in methods}
for name, key, floor in rows:
    a = R.get(key)
    if a is None:
        print(f"{name:<22} {'-':>15}")
        ok = False
        continue
    line = f"{name:<22} {a:>15.9g}"
    for m in methods:
        b = S[m].get(key)
        if b is None:
            line += f" {'-':>15} {'':>11}"
            ok = False
            continue
        if floor is None:
            line += f" {b:>15.9g} {(a - b) * 1e3:>+8.3f} ms"
            continue
        d = (a - b) / max(abs(b), floor) * 100.0
        if abs(d) > worst[m][0]:
            worst[m] = (abs(d), name)
        if abs(d) > 1.0:
            ok = False
        line += f" {b:>15.9g} {d:>+9.2e} %"
    print(line)
for who, st in [("launchsim", rust.get("stoppage"))] + [(m, scipy["methods"][m]["stoppage"]) for m in methods]:
    if st:
        print(f"stoppage ({who}): {st}")
        ok = False
print()
for m in methods:
    print(f"launchsim vs {m}: largest |Δ| {worst[m][0]:.2e} % ({worst[m][1].strip()})")
tr = rust["median_s"]
print(f"wall time of one run (median): launchsim {tr * 1e3:.3f} ms ({rust['runs']} runs; launcher "
      f"{rust['launcher_median_s'] * 1e3:.3f} ms, flight {rust['flight_median_s'] * 1e3:.3f} ms)")
for m in methods:
    s = scipy["methods"][m]
    print(f"  {m}: {s['median_s'] * 1e3:.1f} ms ({scipy['runs']} runs, {s['nfev']} rhs calls: launcher "
          f"{s['launcher_nfev']} in {s['launcher_median_s'] * 1e3:.1f} ms, flight {s['flight_nfev']} in "
          f"{s['flight_median_s'] * 1e3:.1f} ms)")
fast = True
parts = []
for m in methods:
    s = scipy["methods"][m]
    ratio = s["median_s"] / tr
    fast &= ratio >= 100.0
    parts.append(f"{ratio:.0f}x vs {m} (launcher {s['launcher_median_s'] / rust['launcher_median_s']:.0f}x, "
                 f"flight {s['flight_median_s'] / rust['flight_median_s']:.0f}x)")
print("speed-up, launch + flight: " + ", ".join(parts) + " (≥ 100x: " + ("yes" if fast else "NO") + ")")
print("values within 1 %: " + ("yes" if ok else "NO"))
sys.exit(0 if ok and fast else 1)
PY
