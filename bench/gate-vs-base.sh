#!/usr/bin/env bash
# The cueing stage's cost before and after a change, side by side in one
# run: `launchsim bench cueing` of two builds, interleaved ROUNDS times
# (default 3), MFU scenario and the white-noise stress.
#   bench/gate-vs-base.sh BASE_BINARY [ROUNDS]
# e.g. git worktree add /tmp/base ceea7df && (cd /tmp/base && cargo build --release)
#      bench/gate-vs-base.sh /tmp/base/target/release/launchsim 3
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/system-deps
base="$1"; rounds="${2:-3}"
new=target/release/launchsim
cargo build --release --locked -q
for r in $(seq "$rounds"); do
  for which in base new; do
    bin=$base; [ "$which" = new ] && bin=$new
    "$bin" bench cueing --duration 60s | sed -n "s/^RESULT \(cueing_[a-z]*_tick_us\)/$which round $r \1/p"
  done
done
