#!/usr/bin/env bash
# Recorder and re-simulation benchmarks (release build):
#  1. `launchsim bench recorder --frames 60000`: the recorder's sustained rate
#     (messages/s, MB/s) against the 7000 messages/s of a 1 kHz run, and the
#     file size of one minute at 1 kHz, twice;
#  2. a real 1 kHz run of SECONDS with two launches, recorded: file size per
#     minute and the recorder thread's CPU share of the run;
#  3. `launchsim resim` of that recording: speed as a multiple of real time.
#   bench/recording.sh [SECONDS]    (default 20)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/system-deps
secs=${1:-20}
cargo build --release --locked --quiet
LS=target/release/launchsim
out=$(mktemp -d)
for r in 1 2; do $LS bench recorder --frames 60000 --dir "$out" | grep '^RESULT'; done
LAUNCHSIM_IOX_PREFIX=lsbrec_ $LS run --no-ros --duration "${secs}s" --fire-at 1s --fire-at "$((secs / 2))s" \
  --record-dir "$out/rec" > "$out/run.txt"
grep '^recording:' "$out/run.txt"
file=$(ls "$out"/rec/*.mcap)
bytes=$(stat -c %s "$file")
cpu=$(sed -n 's/.*recorder CPU \([0-9.]*\) s.*/\1/p' "$out/run.txt")
t0=$(date +%s.%N); $LS resim "$file" > "$out/resim.txt"; t1=$(date +%s.%N)
cat "$out/resim.txt"
python3 - "$secs" "$bytes" "$cpu" "$t0" "$t1" <<'PY'
import sys
secs, size, cpu, t0, t1 = float(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
print(f"RESULT run seconds={secs:.0f} file_mb={size/1e6:.2f} mb_per_min={size/1e6*60/secs:.2f} recorder_cpu_s={cpu:.2f} cpu_share={cpu/secs*100:.1f}%")
print(f"RESULT resim seconds={t1-t0:.2f} x_realtime={secs/(t1-t0):.0f}")
PY
rm -rf "$out"
