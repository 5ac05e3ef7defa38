#!/usr/bin/env bash
# Prints ftc's benchmark figures on this machine.
# Usage: bench/run_benchmarks.sh [sim|lockstep|loss|profiles|transport|realtime|dimensions|scale|rt-hosts|security|all]
# Everything runs on loopback, or (multihost_bench.py, as root) in network namespaces it deletes.
# Figures of one invocation are measured side by side.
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
  echo "== Lock-step over DDS vs the raw DDS ring (same N, same ring topology, same transport) =="
  echo "   ring(N): N processes on ftc's bus and QoS; ring(N) fdds: the same with Fast DDS's default"
  echo "   timing of reliable writers (heartbeat 3 s, piggyback, no NACK suppression: Fast DDS's defaults);"
  echo "   ring(N+2): as many processes as lock-step (N followers, leader, plant)."
  echo "   Lock-step uses the implicit scheme (Euler diverges on the N = 20 ring at dt = 1e-5; the"
  echo "   rate does not depend on the scheme) and counts only complete runs."
  echo "   lock-step: over UDP as the rings (--transport udp); lock-step shm: shared memory, ftc run's"
  echo "   default for lock-step on one machine (docs/dds.md, \"Shared memory\")."
  printf "%-4s %8s %10s %12s %12s %10s %10s %8s %8s %12s %9s\n" N periods "ring(N)" "ring(N) fdds" "ring(N+2)" \
    "lock-step" "shm" "vs ring" "vs fdds" "vs ring(N+2)" "shm/ring"
  rate_of() {
    python3 - "$1" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("failed" if s.get("partial", True) else "%.1f" % s["distributed"]["periods_per_second"])
PY
  }
  for n in 5 10 20; do
    case $n in 5) periods=10000 ;; 10) periods=6000 ;; *) periods=3000 ;; esac
    ring=$("$BIN/ftc-bench-ring" "$n" 5000)
    raw=$("$BIN/ftc-bench-ring" "$n" 5000 --fastdds-timing)
    ring2=$("$BIN/ftc-bench-ring" "$((n + 2))" 5000)
    python3 bench/make_scenario.py "$n" "$(python3 -c "print($periods * 1e-5)")" > "$tmp/ring-$n.yaml"
    for t in udp shm; do
      "$BIN/ftc" run "$tmp/ring-$n.yaml" --mode lockstep --scheme implicit --transport "$t" --out "$tmp/run-$n-$t" \
        --no-progress >/dev/null 2>&1 || true
    done
    lock=$(rate_of "$tmp/run-$n-udp/summary.json")
    shm=$(rate_of "$tmp/run-$n-shm/summary.json")
    if [ "$lock" = failed ] || [ "$shm" = failed ]; then
      printf "%-4s %8s %10s %12s %12s %10s %10s\n" "$n" "$periods" "$ring" "$raw" "$ring2" "$lock" "$shm"
      continue
    fi
    ratio() { python3 -c "print('%.2f' % ($1 / $2))"; }
    printf "%-4s %8s %10s %12s %12s %10s %10s %8s %8s %12s %9s\n" "$n" "$periods" "$ring" "$raw" "$ring2" "$lock" \
      "$shm" "$(ratio "$lock" "$ring")" "$(ratio "$lock" "$raw")" "$(ratio "$lock" "$ring2")" "$(ratio "$shm" "$ring")"
  done
  echo
  # FTC_BASELINE_BIN=DIR (the bin/ of another build, say the previous commit's): the same
  # lock-step runs with it and with this build, alternating, two pairs per N and transport, so
  # that the two are measured side by side on the same machine state.
  if [ -n "${FTC_BASELINE_BIN:-}" ]; then
    echo "== Lock-step periods/s: this build against FTC_BASELINE_BIN=$FTC_BASELINE_BIN (two pairs, alternating) =="
    printf "%-4s %-4s %24s %24s %8s\n" N via "baseline" "this build" "ratio"
    for n in 5 10 20; do
      for t in shm udp; do
        base="" this=""
        for rep in 1 2; do
          for which in baseline this; do
            bin=$([ "$which" = baseline ] && echo "$FTC_BASELINE_BIN" || echo "$BIN")
            rm -rf "$tmp/ab"
            "$bin/ftc" run "$tmp/ring-$n.yaml" --mode lockstep --scheme implicit --transport "$t" --bin-dir "$bin" \
              --out "$tmp/ab" --no-progress >/dev/null 2>&1 || true
            r=$(rate_of "$tmp/ab/summary.json")
            if [ "$which" = baseline ]; then base="$base $r"; else this="$this $r"; fi
          done
        done
        ratio=$(python3 -c "import sys; b=[float(x) for x in '$base'.split() if x!='failed']; t=[float(x) for x in '$this'.split() if x!='failed']; print('%.2f' % (sum(t)/len(t)/(sum(b)/len(b))) if b and t else 'n/a')")
        printf "%-4s %-4s %24s %24s %8s\n" "$n" "$t" "$base" "$this" "$ratio"
      done
    done
    echo
  fi
fi

if [ "$what" = loss ] || [ "$what" = all ]; then
  bench/loss_bench.sh "$BIN"
  echo
fi

if [ "$what" = profiles ] || [ "$what" = all ]; then
  bench/profile_bench.sh "$BIN"
  echo
fi

if [ "$what" = transport ] || [ "$what" = all ]; then
  bench/transport_bench.sh "$BIN"
  echo
fi

if [ "$what" = security ] || [ "$what" = all ]; then
  bench/security_bench.sh "$BIN"
  echo
  # Across hosts too, where lock-step is best effort with resends: network namespaces, as root.
  if [ "$(id -u)" = 0 ]; then python3 bench/multihost_bench.py "$BIN" 3; else echo "(multihost_bench.py: needs root)"; fi
  echo
fi

if [ "$what" = scale ]; then  # not in `all`: N = 100 takes minutes and loads the machine for them
  python3 bench/scale_bench.py "$BIN" 5 20 50 100 200
  echo
fi

if [ "$what" = rt-hosts ]; then  # not in `all`: eight 4 s runs of 22 agents at 1 kHz
  python3 bench/realtime_hosts_bench.py "$BIN" 8
  echo
fi

if [ "$what" = dimensions ] || [ "$what" = all ]; then
  bench/dimension_bench.sh "$BIN"
  echo
fi

if [ "$what" = realtime ] || [ "$what" = all ]; then
  if [ -x bench/realtime_bench.sh ]; then bench/realtime_bench.sh "$BIN"; fi
fi
