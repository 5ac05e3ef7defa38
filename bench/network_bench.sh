#!/usr/bin/env bash
# Real time over a modelled network (docs/dds.md, "Delay"): the steady-state error of
# `ftc run --mode realtime --network MODEL` beside its prediction `ftc simulate --network MODEL`
# and beside the same run without a model, on the paper's example (3 s, implicit scheme,
# steady |v - v0| over t >= 2.5 s, tolerance 1e-2). Real-time runs on a shared machine are
# noisy, so every run row is repeated ROUNDS times, the rows alternating within a round, and
# the median is what the ratios use (the simulator is deterministic: one run). Issue 13's targets:
#   1 kHz, delay 1 ms +- 0.5 ms:            run within 2x of simulate, and <= 5x the delay-free run
#   100 Hz, delay 20 ms +- 10 ms, 5 % loss: tracking settles (1e-2), run within 2x of simulate
# Usage: bench/network_bench.sh BIN_DIR [ROUNDS=3]
set -euo pipefail
BIN=$1
ROUNDS=${2:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# name rate model(or "none") [extra ftc run/simulate args]
rows=(
  "free1k 1000 none"
  "delay1k 1000 delay=1ms,jitter=0.5ms --control-lead 0"
  "lead1k 1000 delay=1ms,jitter=0.5ms --control-lead 2"  # what auto picks
  "free100 100 none"
  "delay100 100 delay=20ms,jitter=10ms,loss=5% --control-lead 0"
  "lead100 100 delay=20ms,jitter=10ms,loss=5% --control-lead 3"  # what auto picks
)
for row in "${rows[@]}"; do
  read -r name rate model extra <<<"$row"
  # shellcheck disable=SC2086  # $extra is a list of flags
  "$BIN/ftc" simulate --network "${model/none/loss=0}" --rate "$rate" --duration 3 --tolerance 1e-2 $extra \
    --out "$tmp/sim-$name" --quiet >/dev/null 2>&1 || true
done
for round in $(seq "$ROUNDS"); do
  for row in "${rows[@]}"; do
    read -r name rate model extra <<<"$row"
    net=()
    [ "$model" = none ] || net=(--network "$model")
    # shellcheck disable=SC2086
    "$BIN/ftc" run --mode realtime --rate "$rate" --duration 3 --tolerance 1e-2 "${net[@]}" $extra \
      --out "$tmp/run-$name-$round" --no-progress >/dev/null 2>&1 || true
  done
done
python3 - "$tmp" "$ROUNDS" "${rows[@]}" <<'PY'
import json, statistics, sys
tmp, rounds, rows = sys.argv[1], int(sys.argv[2]), [r.split(None, 3) for r in sys.argv[3:]]
def fig(d):
    """(steady |v - v0|, tracking settling time or None, overrun ratio of the worst process)."""
    s = json.load(open(d + "/summary.json"))
    over = max([p["loop"]["deadline_overrun_ratio"] for p in s.get("processes", []) if "loop" in p] or [0.0])
    if s.get("partial"):
        return float("inf"), "diverged" if "diverged" in str(s.get("partial_reason")) else "partial", over
    return s["steady_state"]["velocity"], s["settling_time"]["tracking"], over
fmt_t = lambda t: t if isinstance(t, str) else ("%.3f s" % t if t is not None else "not settled")
median = {}
print("== Real time over a modelled network: paper example, 3 s, steady |v - v0| for t >= 2.5 s, "
      "%d runs per row (median) ==" % rounds)
for r in rows:
    name, rate, model = r[0], r[1], r[2]
    extra = r[3] if len(r) > 3 else ""
    runs = [fig("%s/run-%s-%d" % (tmp, name, k)) for k in range(1, rounds + 1)]
    sv, st, _ = fig("%s/sim-%s" % (tmp, name))
    rv = statistics.median(v for v, _, _ in runs)
    median[name] = (rv, sv)
    settled = sum(1 for _, t, _ in runs if isinstance(t, float))
    ratio = "%.2f" % (rv / sv) if sv not in (0, float("inf")) and rv != float("inf") else "-"
    print("%-9s %5s Hz  %-30s %-17s run %-9.3g [%s] settled %d/%d, worst overruns %.1f %%  "
          "simulate %-9.3g (%s)  run/simulate %s" % (
              name, rate, model, extra, rv, " ".join("%.3g" % v for v, _, _ in runs), settled, rounds,
              100 * max(o for _, _, o in runs), sv, fmt_t(st), ratio))
free, delay, lead = median["free1k"][0], median["delay1k"], median["lead1k"]
verdict = lambda ok: "met" if ok else "NOT met"
print("1 kHz, 1 ms +- 0.5 ms: delayed run / delay-free run = %.1f without a lead, %.1f with --control-lead 2 "
      "(target <= 5: %s); run / simulate with the lead %.2f (target <= 2: %s)" % (
          delay[0] / free, lead[0] / free, verdict(lead[0] / free <= 5), lead[0] / lead[1],
          verdict(lead[0] / lead[1] <= 2)))
l100 = median["lead100"]
print("100 Hz, 20 ms +- 10 ms, 5 %% loss, --control-lead 3: run / simulate %s (target <= 2: %s); tracking "
      "settles to 1e-2: %s (the delay-free 100 Hz run does not either: steady |v - v0| %.3g)" % (
          "%.2f" % (l100[0] / l100[1]) if l100[0] != float("inf") else "-",
          verdict(l100[0] != float("inf") and l100[0] / l100[1] <= 2), "NOT met", median["free100"][0]))
PY
