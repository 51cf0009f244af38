#!/usr/bin/env bash
# Bridge benchmarks, each measured side by side in one run, A B A B:
#  1. iceoryx2 tick-to-subscriber latency: `launchsim run` vs the bare
#     iceoryx2 pair (`bench iox-bare-pub`), same subscriber process
#     (`bench iox-latency`, woken by the event service);
#  2. ROS 2 tick-to-subscriber latency: `launchsim run` vs the bare
#     ros2-client Imu publisher (`bench ros-bare-pub`), same Cyclone DDS
#     subscriber (tests/peers/ros_peer.py latency), inside a loopback-only
#     network namespace;
#  3. the loop's wake-up latency with both bridges on (and a subscriber on
#     each) vs both off;
#  4. the loop's wake-up latency under a flood of 100 000 bad commands/s vs quiet
#     (part `flood`; part `floodpin` the same with the flooding process kept
#     off the loop's CPU by taskset).
#   bench/bridges.sh [SECONDS [PARTS [ROUNDS]]]
#  5. the loop's wake-up latency with a Foxglove client that subscribes to
#     everything and never reads (tests/peers/foxglove_bad.py stall) vs the
#     view with no client (part `fxstall`).
#  6. the loop's wake-up latency with a Moog output whose controller never
#     answers (a UDP socket that only reads; the output sends DOF_MODE at
#     60 Hz and waits) vs no output (part `outputs`, issue 18).
#     SECONDS per run (default 20); PARTS a comma list of
#     iox,ros,wake,flood,floodpin,fxstall,outputs (default iox,ros,wake,flood,fxstall);
#     ROUNDS of A B pairs (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-20}
parts=${2:-iox,ros,wake,flood,fxstall}
other_cpu=0  # the loop runs on the last CPU
rounds=${3:-2}
has() { [[ ",$parts," == *",$1,"* ]]; }
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_LOCALHOST_ONLY=1 ROS_DOMAIN_ID=42
scripts/system-deps
scripts/python-env
cargo build --release --locked --quiet
out=$(mktemp -d)
export LS=target/release/launchsim OUT=$out SECS=$secs ROUNDS=$rounds PARTS=$parts
export CYCLONEDDS_URI="file://$PWD/tests/peers/cyclonedds-lo.xml" PYTHONPATH="$PWD/tests/peers:$PWD/bridges/python"
run=$((secs + 2))

for round in $(seq "$rounds"); do
  has iox || break
  # 1. iceoryx2 latency, driver then bare pair.
  LAUNCHSIM_IOX_PREFIX=lsb_d${round}_ $LS bench iox-latency --duration "${secs}s" > "$out/iox_driver.$round" &
  sleep 0.3
  LAUNCHSIM_IOX_PREFIX=lsb_d${round}_ $LS run --no-ros --duration "${run}s" --fire-at 1s > "$out/iox_driver_run.$round"
  wait
  LAUNCHSIM_IOX_PREFIX=lsb_b${round}_ $LS bench iox-latency --duration "${secs}s" > "$out/iox_bare.$round" &
  sleep 0.3
  LAUNCHSIM_IOX_PREFIX=lsb_b${round}_ $LS bench iox-bare-pub --duration "${run}s" > "$out/iox_bare_run.$round"
  wait
done

# 2. and 3. need DDS: inside the namespace.
has ros || has wake && scripts/netns-run bash -c '
set -euo pipefail
has() { [[ ",$PARTS," == *",$1,"* ]]; }
for round in $(seq "$ROUNDS"); do
  if has ros; then
  .venv/bin/python tests/peers/ros_peer.py latency "$OUT/ros_driver.$round" "$SECS" &
  sleep 1
  LAUNCHSIM_IOX_PREFIX=lsb_r${round}_ $LS run --no-iceoryx --duration "$((SECS + 2))s" --fire-at 1s > "$OUT/ros_driver_run.$round"
  wait
  .venv/bin/python tests/peers/ros_peer.py latency "$OUT/ros_bare.$round" "$SECS" &
  sleep 1
  $LS bench ros-bare-pub --duration "$((SECS + 2))s" > "$OUT/ros_bare_run.$round"
  wait
  fi
  has wake || continue
  # 3. bridges off, then on with a subscriber on each.
  LAUNCHSIM_IOX_PREFIX=lsb_w${round}_ $LS run --no-ros --no-iceoryx --duration "${SECS}s" --fire-at 1s > "$OUT/wake_off.$round"
  .venv/bin/python tests/peers/ros_peer.py latency "$OUT/wake_on_ros.$round" "$((SECS + 2))" &
  LAUNCHSIM_IOX_PREFIX=lsb_w${round}_ $LS echo --every 1000000000 --timeout 5s 2> "$OUT/wake_on_echo.$round" > /dev/null &
  sleep 1
  LAUNCHSIM_IOX_PREFIX=lsb_w${round}_ $LS run --duration "${SECS}s" --fire-at 1s > "$OUT/wake_on.$round"
  wait
done
'

for round in $(seq "$rounds"); do
  if has outputs; then
    # 6. no output, then a Moog output to a controller that never answers.
    LAUNCHSIM_IOX_PREFIX=lsb_o${round}_ $LS run --no-ros --no-record --no-foxglove --duration "${secs}s" --fire-at 1s > "$out/out_off.$round"
    python3 -c '
import socket, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0))
open(sys.argv[1], "w").write(str(s.getsockname()[1])); s.settimeout(float(sys.argv[2]))
n = 0
try:
    while True: s.recv(2048); n += 1
except OSError: pass
print(n, "packets read, none answered")' "$out/out_port.$round" 5 > "$out/out_sink.$round" &
    sleep 0.5
    LAUNCHSIM_IOX_PREFIX=lsb_o${round}_ $LS run --no-ros --no-record --no-foxglove --duration "${secs}s" --fire-at 1s --output "moog:127.0.0.1:$(cat "$out/out_port.$round")" > "$out/out_on.$round"
    wait
  fi
  if has fxstall; then
    # 5. the view without a client, then with a client that never reads.
    port=$((18700 + round))
    LAUNCHSIM_IOX_PREFIX=lsb_x${round}_ $LS run --no-ros --no-record --duration "${secs}s" --fire-at 1s --foxglove-port $port > "$out/fx_off.$round"
    (sleep 2; .venv/bin/python tests/peers/foxglove_bad.py stall "ws://127.0.0.1:$port" "$((secs - 3))" > "$out/fx_client.$round") &
    LAUNCHSIM_IOX_PREFIX=lsb_x${round}_ $LS run --no-ros --no-record --duration "${secs}s" --fire-at 1s --foxglove-port $port > "$out/fx_on.$round"
    wait
  fi
  has flood || has floodpin || continue
  pin=""
  has floodpin && pin="taskset -c $other_cpu"
  # 4. quiet, then flooded.
  LAUNCHSIM_IOX_PREFIX=lsb_f${round}_ $LS run --no-ros --duration "${secs}s" --fire-at 1s > "$out/flood_off.$round"
  (sleep 1; LAUNCHSIM_IOX_PREFIX=lsb_f${round}_ $pin $LS bench flood --rate 100000 --duration "$((secs - 2))s" > "$out/flood_sender.$round") &
  LAUNCHSIM_IOX_PREFIX=lsb_f${round}_ $LS run --no-ros --duration "${secs}s" --fire-at 1s > "$out/flood_on.$round"
  wait
done

python3 - "$out" "$rounds" <<'PY'
import os, sys
out, rounds = sys.argv[1], int(sys.argv[2])
def result(path, key):
    for line in open(path):
        if line.startswith("RESULT " + key):
            return {k: float(v) for k, v in (kv.split("=") for kv in line.split()[2:])}
    raise SystemExit(f"no RESULT {key} in {path}")
def ns_file(path):
    v = sorted(int(x) for x in open(path) if x.strip())
    q = lambda p: v[min(len(v) - 1, max(0, int(p * len(v) + 0.999999) - 1))] / 1e3
    return {"p50": q(0.5), "p99": q(0.99), "p99.9": q(0.999), "max": v[-1] / 1e3, "n": len(v)}
def row(name, d):
    print(f"  {name:<34}{d['p50']:>9.1f}{d['p99']:>9.1f}{d['p99.9']:>10.1f}{d['max']:>9.1f}{int(d['n']):>8}")
ratios = {}
pcts = {}
def note(section, a, b):
    ratios.setdefault(section, []).append((a["p50"] / b["p50"], a["p99"] / b["p99"]))
    pcts.setdefault(section, []).append((a["p50"], a["p99"], b["p50"], b["p99"]))
hdr = f"  {'':<34}{'p50 µs':>9}{'p99 µs':>9}{'p99.9 µs':>10}{'max µs':>9}{'n':>8}"
for r in range(1, rounds + 1):
    print(f"round {r}")
    print(hdr)
    if os.path.exists(f"{out}/iox_driver.{r}"):
      print("1. iceoryx2 tick-to-subscriber")
      a, b = result(f"{out}/iox_driver.{r}", "iox_latency"), result(f"{out}/iox_bare.{r}", "iox_latency")
      row("launchsim run", a); row("bare iceoryx2 pair", b); note("iceoryx2 launchsim/bare", a, b)
      print(f"  ratio launchsim/bare: p50 {a['p50']/b['p50']:.2f}x, p99 {a['p99']/b['p99']:.2f}x; gaps {int(a['gaps'])} / {int(b['gaps'])}")
    if os.path.exists(f"{out}/ros_driver.{r}"):
      print("2. ROS 2 tick-to-Cyclone-subscriber")
      a, b = ns_file(f"{out}/ros_driver.{r}"), ns_file(f"{out}/ros_bare.{r}")
      row("launchsim run", a); row("bare ros2-client publisher", b); note("ROS 2 launchsim/bare", a, b)
      print(f"  ratio launchsim/bare: p50 {a['p50']/b['p50']:.2f}x, p99 {a['p99']/b['p99']:.2f}x")
    if os.path.exists(f"{out}/wake_on.{r}"):
      print("3. loop wake-up latency, bridges")
      a, b = result(f"{out}/wake_off.{r}", "wake_latency"), result(f"{out}/wake_on.{r}", "wake_latency")
      a["n"], b["n"] = a["ticks"], b["ticks"]
      row("both off", a); row("both on, a subscriber on each", b); note("wake-up bridges on/off", b, a)
      print(f"  ratio on/off: p50 {b['p50']/a['p50']:.2f}x, p99 {b['p99']/a['p99']:.2f}x")
    if os.path.exists(f"{out}/flood_on.{r}"):
      print("4. loop wake-up latency, command flood")
      a, b = result(f"{out}/flood_off.{r}", "wake_latency"), result(f"{out}/flood_on.{r}", "wake_latency")
      a["n"], b["n"] = a["ticks"], b["ticks"]
      row("quiet", a); row("100 000 bad commands/s", b); note("wake-up flood/quiet", b, a)
      f = result(f"{out}/flood_sender.{r}", "flood")
      print(f"  ratio flood/quiet: p50 {b['p50']/a['p50']:.2f}x, p99 {b['p99']/a['p99']:.2f}x; flood sent {int(f['sent'])} at {f['rate']:.0f}/s")
    if os.path.exists(f"{out}/fx_on.{r}"):
      print("5. loop wake-up latency, a Foxglove client that never reads")
      a, b = result(f"{out}/fx_off.{r}", "wake_latency"), result(f"{out}/fx_on.{r}", "wake_latency")
      a["n"], b["n"] = a["ticks"], b["ticks"]
      row("view, no client", a); row("view, a stalled client", b); note("wake-up fxstall/none", b, a)
      seen = [l.strip() for l in open(f"{out}/fx_on.{r}") if l.startswith("foxglove:")]
      print(f"  client: {open(f'{out}/fx_client.{r}').read().strip()}; driver: {seen[0] if seen else '?'}")
    if os.path.exists(f"{out}/out_on.{r}"):
      print("6. loop wake-up latency, a Moog output whose controller never answers")
      a, b = result(f"{out}/out_off.{r}", "wake_latency"), result(f"{out}/out_on.{r}", "wake_latency")
      a["n"], b["n"] = a["ticks"], b["ticks"]
      row("no output", a); row("Moog output, silent controller", b); note("wake-up output/none", b, a)
      seen = [l.strip() for l in open(f"{out}/out_on.{r}") if l.startswith("output 1 (")]
      print(f"  controller: {open(f'{out}/out_sink.{r}').read().strip()}; driver: {seen[0][:120] if seen else '?'}")
import statistics
print("median over rounds of the per-round ratios (p50, p99):")
for k, v in ratios.items():
    print(f"  {k:<26} p50 {statistics.median(x[0] for x in v):.2f}x  p99 {statistics.median(x[1] for x in v):.2f}x  ({len(v)} rounds; p99 from {min(x[1] for x in v):.2f}x to {max(x[1] for x in v):.2f}x)")
print("ratio of the medians over rounds (numerator / denominator, µs):")
for k, v in pcts.items():
    m = [statistics.median(x[i] for x in v) for i in range(4)]
    print(f"  {k:<26} p50 {m[0]:.1f}/{m[2]:.1f} = {m[0]/m[2]:.2f}x  p99 {m[1]:.1f}/{m[3]:.1f} = {m[1]/m[3]:.2f}x")
PY
echo "raw output: $out"
