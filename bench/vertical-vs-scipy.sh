#!/usr/bin/env bash
# The Table 2 sweep (11 delays, 5 shots) on the BM-21's vertical 5-DOF model
# with the same force: launchsim (RK4 at 0.5 ms, one thread) against SciPy's
# solve_ivp RK45 (rtol 1e-8, atol 1e-12, max_step 2.5 ms), side by side in
# one run; prints both wall times per sweep, their ratio and the largest
# difference between the two sets of bounce angles.
#   bench/vertical-vs-scipy.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/system-deps
rounds=${1:-3}
scripts/python-env
.venv/bin/python -c "import scipy" 2>/dev/null || .venv/bin/pip install -q --disable-pip-version-check scipy
cargo build --release --locked --quiet
for r in $(seq "$rounds"); do
  target/release/launchsim bench vertical-sweep --repeat 20 > /tmp/ls-vs.$$ 
  .venv/bin/python bench/vertical_scipy.py 1 > /tmp/py-vs.$$
  .venv/bin/python - /tmp/ls-vs.$$ /tmp/py-vs.$$ <<'PY'
import sys
def load(p):
    rows, t = {}, None
    for l in open(p):
        w = l.split()
        if w[0] == "TS": rows[w[1]] = [float(x) for x in w[2:]]
        if w[0] == "RESULT": t = float(w[2])
    return rows, t
a, ta = load(sys.argv[1]); b, tb = load(sys.argv[2])
scale = max(abs(v) for r in b.values() for v in r)
diff = max(abs(x - y) for k in a for x, y in zip(a[k], b[k]))
print(f"launchsim {ta*1e3:.2f} ms  scipy {tb*1e3:.1f} ms  ratio {tb/ta:.0f}x  max |Δθ| {diff:.2e} rad of {scale:.2e}")
PY
done
rm -f /tmp/ls-vs.$$ /tmp/py-vs.$$
