#!/usr/bin/env bash
# Wake-up latency of launchsim's paced loop next to the machine's own timer
# latency, measured side by side in one run: cyclictest (Debian rt-tests) and
# `launchsim bench loop`, same SCHED_FIFO priority, same CPU, same 1 kHz
# interval, same duration, one after the other, twice (A B A B).
#   bench/loop-vs-cyclictest.sh [SECONDS]    (default 20)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/system-deps
secs=${1:-20}
cpu=$(( $(nproc) - 1 ))
command -v cyclictest >/dev/null || { apt-get update -qq && apt-get install -y -qq rt-tests; }
cargo build --release --locked --quiet
out=$(mktemp -d)
for round in 1 2; do
  cyclictest -m -p 80 -i 1000 -D "${secs}s" -t 1 -a "$cpu" -q -h 10000 > "$out/cyclictest.$round"
  target/release/launchsim bench loop --duration "${secs}s" --rate-hz 1000 --rt-priority 80 --cpu "$cpu" \
    > "$out/launchsim.$round"
done
python3 - "$out" <<'PY'
import sys, glob, re
out = sys.argv[1]
def cyclic(path):
    counts = {}
    overflow = 0
    for line in open(path):
        m = re.match(r'^(\d+)\s+(\d+)\s*$', line)
        if m:
            counts[int(m.group(1))] = counts.get(int(m.group(1)), 0) + int(m.group(2))
        m = re.match(r'# Histogram Overflows: (\d+)', line)
        if m:
            overflow += int(m.group(1))
    n = sum(counts.values()) + overflow
    def q(p):
        rank, seen = max(1, int(p * n + 0.999999)), 0
        for us in sorted(counts):
            seen += counts[us]
            if seen >= rank:
                return float(us)
        return float('inf')
    mx = [int(x) for x in re.findall(r'# Max Latencies: (\d+)', open(path).read())]
    return n, q(0.5), q(0.99), q(0.999), (mx[0] if mx else float('nan'))
def ours(path):
    for line in open(path):
        if line.startswith('RESULT'):
            d = dict(kv.split('=') for kv in line.split()[2:])
            return int(d['ticks']), float(d['p50']), float(d['p99']), float(d['p99.9']), float(d['max'])
print(f"{'round':<6}{'tool':<22}{'samples':>8}{'p50 µs':>9}{'p99 µs':>9}{'p99.9 µs':>10}{'max µs':>9}")
ratios = []
for r in (1, 2):
    c = cyclic(f"{out}/cyclictest.{r}")
    l = ours(f"{out}/launchsim.{r}")
    for name, v in (("cyclictest", c), ("launchsim bench loop", l)):
        print(f"{r:<6}{name:<22}{v[0]:>8}{v[1]:>9.1f}{v[2]:>9.1f}{v[3]:>10.1f}{v[4]:>9.1f}")
    ratios.append((l[1] / c[1] if c[1] else float('nan'), l[2] / c[2] if c[2] else float('nan')))
for r, (a, b) in enumerate(ratios, 1):
    print(f"round {r}: launchsim/cyclictest p50 {a:.2f}x, p99 {b:.2f}x")
PY
echo "raw output: $out"
