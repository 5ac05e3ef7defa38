#!/usr/bin/env bash
# Real time over a modelled network (docs/dds.md, "Loss and delay"): the steady-state error of
# `ftc run --mode realtime --network MODEL` beside its prediction `ftc simulate --network MODEL`
# and beside the same run without a model, on the paper's example (3 s, implicit scheme,
# steady state over the last sixth of the run, tolerance 1e-2). Issue 13's targets:
#   1 kHz, delay 1 ms +- 0.5 ms:            run within 2x of simulate, and <= 5x the delay-free run
#   100 Hz, delay 20 ms +- 10 ms, 5 % loss: tracking settles (1e-2), run within 2x of simulate
# Usage: bench/network_bench.sh BIN_DIR
set -euo pipefail
BIN=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
row() {  # name rate model(or "none") [extra ftc run/simulate args] -> one line of figures
  local name=$1 rate=$2 model=$3
  shift 3
  local extra=("$@")
  local net=()
  [ "$model" = none ] || net=(--network "$model")
  "$BIN/ftc" run --mode realtime --rate "$rate" --duration 3 --tolerance 1e-2 "${net[@]}" "${extra[@]}" \
    --out "$tmp/run-$name" --no-progress >/dev/null 2>&1 || true
  "$BIN/ftc" simulate --network "${model/none/loss=0}" --rate "$rate" --duration 3 --tolerance 1e-2 "${extra[@]}" \
    --out "$tmp/sim-$name" --quiet >/dev/null 2>&1 || true
  python3 - "$name" "$rate" "$model" "$tmp/run-$name" "$tmp/sim-$name" <<'PY'
import json, sys
name, rate, model, run_dir, sim_dir = sys.argv[1:]
def fig(d):
    s = json.load(open(d + "/summary.json"))
    if s.get("partial"):
        return float("inf"), "diverged" if "diverged" in str(s.get("partial_reason")) else "partial"
    v = s["steady_state"]["velocity"]
    t = s["settling_time"]["tracking"]
    return v, ("%.3f s" % t) if t is not None else "not settled"
rv, rt = fig(run_dir)
sv, st = fig(sim_dir)
print("%-9s %5s Hz  %-30s run |v-v0| %-9.3g (%-11s)  simulate %-9.3g (%-11s)  run/simulate %s" % (
    name, rate, model, rv, rt, sv, st, "%.2f" % (rv / sv) if sv not in (0, float("inf")) and rv != float("inf") else "-"))
open(sys.argv[4] + "/../" + name + ".v", "w").write(repr(rv))
PY
}
echo "== Real time over a modelled network: paper example, 3 s, steady |v - v0| for t >= 2.5 s =="
row free1k 1000 none
row delay1k 1000 "delay=1ms,jitter=0.5ms"
row lead1k 1000 "delay=1ms,jitter=0.5ms" --control-lead 2
row free100 100 none
row delay100 100 "delay=20ms,jitter=10ms,loss=5%"
row lead100 100 "delay=20ms,jitter=10ms,loss=5%" --control-lead 3
python3 - "$tmp" <<'PY'
import sys
t = sys.argv[1]
v = lambda n: float(open("%s/%s.v" % (t, n)).read())
print("1 kHz: delayed run / delay-free run = %.1f, with --control-lead 2 %.1f (target <= 5)" % (
    v("delay1k") / v("free1k"), v("lead1k") / v("free1k")))
PY
