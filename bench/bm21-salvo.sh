#!/usr/bin/env bash
# The BM-21's tick during a 40-round salvo at 1 kHz (issue 6), side by side:
#   A. the main job: `launchsim run --profile bm21` with the platform engaged,
#      the `salvo` program (40 rounds, 0.5 s apart) from 0.5 s, publishing on
#      iceoryx2 and ROS 2, recording, and every rocket flown to impact on
#      the flight thread;
#   A0. the same with `--no-flights` (exits reported, nothing flown): what
#      the flights on the other core cost the loop;
#   B. `launchsim bench loop` of the same model and salvo: the executive and
#      the platform alone, no flights, no publishing.
# Alternated N times (default 2). Prints each run's tick-compute line; if
# the flights ran on the tick, A's p99 would carry tens of milliseconds.
# DDS: A runs inside the loopback-only namespace (scripts/netns-run).
set -euo pipefail
cd "$(dirname "$0")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_LOCALHOST_ONLY=1
n=${1:-2}
scripts/system-deps
cargo build --release --locked --quiet
bin=target/release/launchsim
rec=$(mktemp -d)
trap 'rm -rf "$rec"' EXIT
for i in $(seq "$n"); do
  echo "== run $i A: launchsim run --profile bm21 --duration 22s --engage-at 0s --program-at salvo@0.5s"
  scripts/netns-run "$bin" run --profile bm21 --duration 22s --engage-at 0s \
    --program-at salvo@0.5s --record-dir "$rec" |
    grep -E "tick compute|flights:|rounds \(|^RESULT" | sed 's/^/  /'
  echo "== run $i A0: the same with --no-flights"
  scripts/netns-run "$bin" run --profile bm21 --duration 22s --engage-at 0s \
    --program-at salvo@0.5s --record-dir "$rec" --no-flights |
    grep -E "tick compute|^RESULT" | sed 's/^/  /'
  echo "== run $i B: launchsim bench loop --profile bm21 --duration 22s --fire-every 0.5s"
  "$bin" bench loop --profile bm21 --duration 22s --fire-every 0.5s |
    grep -E "tick compute" | sed 's/^/  /'
done
