#!/usr/bin/env bash
# Real-time runs (implicit scheme) at 500 Hz, 1 kHz and 2 kHz for N = 5, 10, 20 followers on the
# ring topology, SCHED_FIFO where permitted (the default): worst process's deadline-overrun
# ratio and jitter p99, worst message age p99,
# steady-state errors. Usage: bench/realtime_bench.sh BIN_DIR
set -euo pipefail
BIN=${1:-build/bin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "== The paper's example at 1 kHz (tolerance 1e-2), against ftc simulate --scheme implicit --period 1e-3 =="
"$BIN/ftc" run --mode realtime --rate 1000 --tolerance 1e-2 --out "$tmp/paper" --no-progress >/dev/null 2>&1 || true
"$BIN/ftc" simulate --scheme implicit --period 1e-3 --tolerance 1e-2 --out "$tmp/paper-sim" >/dev/null 2>&1 || true
python3 - "$tmp/paper/summary.json" "$tmp/paper-sim/summary.json" <<'PY'
import json, sys
r, s = (json.load(open(p)) for p in sys.argv[1:3])
fmt = lambda v: "not settled" if v is None else "%.3f s" % v
print("%-10s %16s %16s %10s %10s %14s %12s" % ("", "obs. pos settle", "tracking settle", "ss pos", "ss vel", "jitter p99 us", "overruns"))
print("%-10s %16s %16s %10.3g %10.3g %14.1f %12.4f%s" % ("realtime", fmt(r["settling_time"]["observer_position"]), fmt(r["settling_time"]["tracking"]),
      r["steady_state"]["position"], r["steady_state"]["velocity"], r["loop"]["jitter_p99_us"], r["loop"]["deadline_overrun_ratio"],
      "  (partial)" if r["partial"] else ""))
print("%-10s %16s %16s %10.3g %10.3g" % ("simulate", fmt(s["settling_time"]["observer_position"]), fmt(s["settling_time"]["tracking"]),
      s["steady_state"]["position"], s["steady_state"]["velocity"]))
PY
echo
echo "== Real time (3 s each, implicit scheme, ring topology; worst process) =="
echo "   ss_*: steady-state max errors of the run; sim_*: the same scenario in ftc simulate, same scheme and period"
printf "%-4s %7s %12s %14s %16s %12s %12s %12s %12s\n" N rate overrun_ratio jitter_p99_us msg_age_p99_us ss_pos ss_vel sim_pos sim_vel
for n in 5 10 20; do
  python3 "$(dirname "$0")/make_scenario.py" "$n" 3 > "$tmp/s-$n.yaml"
  for rate in 500 1000 2000; do
    out="$tmp/rt-$n-$rate"
    "$BIN/ftc" run "$tmp/s-$n.yaml" --mode realtime --rate "$rate" --out "$out" --no-progress >/dev/null 2>&1 || true
    "$BIN/ftc" simulate "$tmp/s-$n.yaml" --scheme implicit --period "$(python3 -c "print(1.0 / $rate)")" --out "$out-sim" >/dev/null 2>&1 || true
    python3 - "$out/summary.json" "$n" "$rate" "$out-sim/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
try:
    ref = json.load(open(sys.argv[4]))["steady_state"]
except (OSError, KeyError, ValueError):
    ref = {"position": float("nan"), "velocity": float("nan")}
if "loop" not in s:
    print("%-4s %7s  run failed: %s" % (sys.argv[2], sys.argv[3], s.get("partial_reason")))
    sys.exit(0)
age = max(v["age_us"]["p99"] for p in s["processes"] if "loop" in p for v in p["loop"]["inputs"].values())
ss = s["steady_state"]
print("%-4s %7s %12.4f %14.1f %16.1f %12.3g %12.3g %12.3g %12.3g%s" % (sys.argv[2], sys.argv[3], s["loop"]["deadline_overrun_ratio"],
      s["loop"]["jitter_p99_us"], age, ss["position"], ss["velocity"], ref["position"], ref["velocity"],
      "  (partial: %s)" % (s.get("partial_reason") or "")[:70] if s["partial"] else
      ("  (overloaded)" if s["loop"].get("overloaded") else "")))
PY
  done
done
