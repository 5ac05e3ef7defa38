#!/usr/bin/env bash
# What agents in R^d cost over DDS: the N = 5 ring with d = 1, 2 and 3 copies of the same scalar
# problem (bench/make_scenario.py), side by side in one invocation:
#   lock-step periods/s (10000 periods, implicit scheme) and its ratio to d = 1;
#   real time at 1 kHz for 2 s: the worst process's deadline-overrun ratio and the steady |v - v0|.
# Usage: bench/dimension_bench.sh BIN_DIR. Everything runs on loopback.
set -euo pipefail
BIN=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "== Agents in R^d over DDS (N = 5 ring, every axis a copy of the scalar problem) =="
printf "%-3s %16s %10s %22s %16s\n" d "lock-step [1/s]" "vs d = 1" "real-time overruns max" "steady |v - v0|"
base=""
for d in 1 2 3; do
  python3 bench/make_scenario.py 5 0.1 "" "$d" > "$tmp/ring-$d.yaml"
  "$BIN/ftc" run "$tmp/ring-$d.yaml" --mode lockstep --scheme implicit --out "$tmp/ls-$d" --no-progress >/dev/null 2>&1 || true
  "$BIN/ftc" run "$tmp/ring-$d.yaml" --mode realtime --rate 1000 --duration 2 --dt 1e-4 --out "$tmp/rt-$d" \
    --no-progress >/dev/null 2>&1 || true
  line=$(python3 - "$tmp/ls-$d/summary.json" "$tmp/rt-$d/summary.json" "$d" "$base" <<'PY'
import json, sys
ls, rt = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
rate = None if ls.get("partial", True) else ls["distributed"]["periods_per_second"]
base = float(sys.argv[4]) if sys.argv[4] else rate
over = max(p["loop"]["deadline_overrun_ratio"] for p in rt["processes"] if "loop" in p)
print("%s %-3s %16s %10s %22.4f %16.3g%s" % (
    "%.1f" % rate if rate else "", sys.argv[3], "%.1f" % rate if rate else "incomplete",
    "%.2f" % (rate / base) if rate and base else "-", over, rt["steady_state"]["velocity"],
    "  (partial: %s)" % rt["partial_reason"] if rt.get("partial") else ""))
PY
)
  [ -z "$base" ] && base=${line%% *}
  echo "${line#* }"
done
