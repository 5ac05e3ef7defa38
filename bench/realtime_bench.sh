#!/usr/bin/env bash
# Real-time runs (implicit scheme) at 500 Hz, 1 kHz and 2 kHz for N = 5, 10, 20 followers on the
# ring topology, SCHED_FIFO where permitted (the default): worst process's deadline-overrun
# ratio and jitter p99, worst message age p99,
# steady-state errors. Usage: bench/realtime_bench.sh BIN_DIR
set -euo pipefail
BIN=${1:-build/bin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "== Real time (3 s each, implicit scheme, ring topology; worst process) =="
printf "%-4s %7s %12s %14s %16s %12s %12s\n" N rate overrun_ratio jitter_p99_us msg_age_p99_us ss_pos ss_vel
for n in 5 10 20; do
  python3 "$(dirname "$0")/make_scenario.py" "$n" 3 > "$tmp/s-$n.yaml"
  for rate in 500 1000 2000; do
    out="$tmp/rt-$n-$rate"
    "$BIN/ftc" run "$tmp/s-$n.yaml" --mode realtime --rate "$rate" --out "$out" --no-progress >/dev/null 2>&1 || true
    python3 - "$out/summary.json" "$n" "$rate" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
if "loop" not in s:
    print("%-4s %7s  run failed: %s" % (sys.argv[2], sys.argv[3], s.get("partial_reason")))
    sys.exit(0)
age = max(v["age_us"]["p99"] for p in s["processes"] if "loop" in p for v in p["loop"]["inputs"].values())
ss = s["steady_state"]
print("%-4s %7s %12.4f %14.1f %16.1f %12.3g %12.3g%s" % (sys.argv[2], sys.argv[3], s["loop"]["deadline_overrun_ratio"],
      s["loop"]["jitter_p99_us"], age, ss["position"], ss["velocity"], "  (partial)" if s["partial"] else ""))
PY
  done
done
