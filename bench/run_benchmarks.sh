#!/usr/bin/env bash
# Prints ftc's benchmark figures on this machine. Usage: bench/run_benchmarks.sh [sim|lockstep|realtime|all]
# Everything runs on loopback. Figures of one invocation are measured side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
BUILD_TYPE=Release BUILD_DIR=$BUILD_DIR scripts/build.sh >/dev/null
BIN=$BUILD_DIR/bin
what=${1:-all}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if [ "$what" = sim ] || [ "$what" = all ]; then
  echo "== In-process simulator (one core; best of 3) =="
  "$BIN/ftc-bench-sim"
  echo
fi

if [ "$what" = lockstep ] || [ "$what" = all ]; then
  echo "== Lock-step over DDS vs the raw DDS ring (same N, same ring topology, same QoS) =="
  printf "%-4s %14s %18s %20s %10s %12s\n" N "ring(N) /s" "ring(N+2) /s" "lock-step periods/s" "vs ring(N)" "vs ring(N+2)"
  for n in 5 10 20; do
    ring=$("$BIN/ftc-bench-ring" "$n" 2000)
    ring2=$("$BIN/ftc-bench-ring" "$((n + 2))" 2000)
    python3 bench/make_scenario.py "$n" 0.03 > "$tmp/ring-$n.yaml"
    "$BIN/ftc" run "$tmp/ring-$n.yaml" --mode lockstep --out "$tmp/run-$n" --no-progress >/dev/null 2>&1 || true
    lock=$(python3 -c "import json;print('%.1f' % json.load(open('$tmp/run-$n/summary.json'))['distributed']['periods_per_second'])")
    printf "%-4s %14s %18s %20s %10s %12s\n" "$n" "$ring" "$ring2" "$lock" \
      "$(python3 -c "print('%.2f' % ($lock / $ring))")" "$(python3 -c "print('%.2f' % ($lock / $ring2))")"
  done
  echo
fi

if [ "$what" = realtime ] || [ "$what" = all ]; then
  if [ -x bench/realtime_bench.sh ]; then bench/realtime_bench.sh "$BIN"; fi
fi
