#!/usr/bin/env bash
# The AGS-17's 5-round burst from rest (the bundled ags17 profile, 0.6 s) on
# launchsim's model (motion-profiles/examples/ags17_burst.rs: RK4 sub-steps
# of the profile's [integration], events located inside them) against its
# SciPy twin (bench/ags17_scipy.py: the same equations and parameters,
# solve_ivp RK45 and LSODA, rtol 1e-8, the events as terminal events, the
# feet's anchors continuous), side by side in one run: per round the
# ignition, the peak chamber pressure, the muzzle velocity, the cycle to the
# next ignition and the body's pitch q[4] and yaw q[5] at the muzzle exit,
# with the differences (relative; the ignition in µs, the bounce angles in
# mrad), the wall times of one run (median) and their ratios. Exits 1 if a
# peak pressure, muzzle velocity or cycle differs by more than 1 % (or the
# bursts differ in rounds). launchsim's ignition is its exit (1 ns
# resolution) less the time in bore; its peak pressure is located (ṗ = 0),
# the twin's is the maximum of its dense output.
#   bench/ags17-vs-scipy.sh [RUST_RUNS [SCIPY_RUNS]]     (defaults 20, 3)
set -euo pipefail
cd "$(dirname "$0")/.."
rust_runs=${1:-20}
scipy_runs=${2:-3}
scripts/python-env
.venv/bin/python -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
  || { echo "bench/ags17_scipy.py needs Python 3.11 or later (tomllib) in .venv" >&2; exit 2; }
.venv/bin/python -c "import scipy" 2>/dev/null || .venv/bin/pip install -q --disable-pip-version-check scipy
cargo build --release --locked --quiet -p motion-profiles --example ags17_burst
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
target/release/examples/ags17_burst "$rust_runs" > "$tmp/rust"
.venv/bin/python bench/ags17_scipy.py "$scipy_runs" > "$tmp/scipy"
head -1 "$tmp/rust"
head -1 "$tmp/scipy"
.venv/bin/python - "$tmp/rust" "$tmp/scipy" <<'PY'
import json, sys
rust = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
scipy = json.loads(open(sys.argv[2]).read().strip().splitlines()[-1])
methods = list(scipy["methods"])
R = rust["rounds"]
S = {m: scipy["methods"][m]["rounds"] for m in methods}
rows = [("ignition s", "ignition_s", "us"), ("peak MPa", "peak_mpa", "rel"),
        ("v0 m/s", "muzzle_m_s", "rel"), ("cycle s", "cycle_s", "rel"),
        ("pitch mrad", "pitch_mrad", "abs"), ("yaw mrad", "yaw_mrad", "abs")]
unit = {"us": "Δ µs", "rel": "Δ %", "abs": "Δ mrad"}
head = f"{'round':>5} {'':<11} {'launchsim':>13}"
for m in methods:
    head += f" {m:>13} {'Δ ' + m:>14}"
print(head)
worst = {m: {k: 0.0 for _, k, _ in rows} for m in methods}
ok = True
for m in methods:
    if len(S[m]) != len(R):
        print(f"the bursts differ: launchsim fired {len(R)} rounds, {m} {len(S[m])}")
        ok = False
for i, r in enumerate(R):
    for name, key, kind in rows:
        a = r.get(key)
        if a is None:
            continue
        line = f"{(i + 1) if key == 'ignition_s' else '':>5} {name:<11} {a:>13.7g}"
        for m in methods:
            b = S[m][i].get(key) if i < len(S[m]) else None
            if b is None:
                line += f" {'-':>13} {'':>14}"
                continue
            if kind == "us":
                d = (a - b) * 1e6
            elif kind == "rel":
                d = (a - b) / b * 100.0
            else:
                d = a - b
            worst[m][key] = max(worst[m][key], abs(d))
            line += f" {b:>13.7g} {d:>+9.4f} {unit[kind].split()[1]:<4}"
        print(line)
if rust.get("stoppage") or any(scipy["methods"][m]["stoppage"] for m in methods):
    print("stoppages: launchsim", rust.get("stoppage"), *(f"{m} {scipy['methods'][m]['stoppage']}" for m in methods))
print()
for m in methods:
    w = worst[m]
    print(f"launchsim vs {m}: largest |Δ| peak {w['peak_mpa']:.4f} %, v0 {w['muzzle_m_s']:.4f} %, "
          f"cycle {w['cycle_s']:.4f} %, ignition {w['ignition_s']:.2f} µs, "
          f"pitch {w['pitch_mrad']:.4f} mrad, yaw {w['yaw_mrad']:.4f} mrad")
    if max(w["peak_mpa"], w["muzzle_m_s"], w["cycle_s"]) > 1.0:
        ok = False
tr = rust["median_s"]
line = f"wall time of one run (median): launchsim {tr * 1e3:.3f} ms ({rust['runs']} runs)"
for m in methods:
    t = scipy["methods"][m]["median_s"]
    line += f", {m} {t * 1e3:.1f} ms ({scipy['runs']} runs, {scipy['methods'][m]['nfev']} rhs calls)"
print(line)
print("speed-up: " + ", ".join(f"{scipy['methods'][m]['median_s'] / tr:.0f}x vs {m}" for m in methods)
      + (" (≥ 100x: " + ("yes" if all(scipy['methods'][m]['median_s'] / tr >= 100 for m in methods) else "no") + ")"))
print("values within 1 %: " + ("yes" if ok else "NO"))
sys.exit(0 if ok else 1)
PY
