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
  echo "   ring(N): N processes; ring(N+2): as many processes as lock-step (N followers, leader, plant)."
  echo "   Lock-step uses the implicit scheme (Euler diverges on the N = 20 ring at dt = 1e-5; the"
  echo "   rate does not depend on the scheme) and counts only complete runs."
  printf "%-4s %8s %14s %18s %20s %10s %12s\n" N periods "ring(N) /s" "ring(N+2) /s" "lock-step periods/s" "vs ring(N)" "vs ring(N+2)"
  for n in 5 10 20; do
    case $n in 5) periods=10000 ;; 10) periods=6000 ;; *) periods=3000 ;; esac
    ring=$("$BIN/ftc-bench-ring" "$n" 5000)
    ring2=$("$BIN/ftc-bench-ring" "$((n + 2))" 5000)
    python3 bench/make_scenario.py "$n" "$(python3 -c "print($periods * 1e-5)")" > "$tmp/ring-$n.yaml"
    "$BIN/ftc" run "$tmp/ring-$n.yaml" --mode lockstep --scheme implicit --out "$tmp/run-$n" --no-progress >/dev/null 2>&1 || true
    lock=$(python3 - "$tmp/run-$n/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("failed" if s.get("partial", True) else "%.1f" % s["distributed"]["periods_per_second"])
PY
)
    if [ "$lock" = failed ]; then
      printf "%-4s %8s %14s %18s %20s\n" "$n" "$periods" "$ring" "$ring2" "run incomplete"
      continue
    fi
    printf "%-4s %8s %14s %18s %20s %10s %12s\n" "$n" "$periods" "$ring" "$ring2" "$lock" \
      "$(python3 -c "print('%.2f' % ($lock / $ring))")" "$(python3 -c "print('%.2f' % ($lock / $ring2))")"
  done
  echo
fi

if [ "$what" = realtime ] || [ "$what" = all ]; then
  if [ -x bench/realtime_bench.sh ]; then bench/realtime_bench.sh "$BIN"; fi
fi
