#!/usr/bin/env bash
# Shared memory against UDP on one machine (docs/dds.md, "Shared memory"): lock-step periods/s
# and discovery time with `ftc run --transport udp` and `--transport shm` (the default for a run
# on one machine), rounds alternated, for the paper's example (N = 5, a process per agent) and
# the 50-follower ring with 25 followers to a process. Then the cost of the cleanup: a run
# killed with SIGKILL (orchestrator and agents), what it leaves in /dev/shm, and what the next
# run removes. Everything stays on 127.0.0.1 and /dev/shm.
# Usage: bench/transport_bench.sh BIN_DIR [ROUNDS]
set -euo pipefail
BIN=$1
rounds=${2:-3}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
shm_before=$(ls /dev/shm | wc -l)
python3 "$here/make_scenario.py" 50 0.01 > "$tmp/ring50.yaml"
run_one() {  # NAME TRANSPORT ARGS...
  local name=$1 transport=$2 out="$tmp/$1-$2-$r"
  shift 2
  "$BIN/ftc" run "$@" --transport "$transport" --out "$out" --no-progress --quiet >/dev/null 2>&1 || true
  python3 -c "
import json
s = json.load(open('$out/summary.json'))
d = s.get('distributed', {})
print('$name', '$transport', 'nan' if s['partial'] else d['periods_per_second'], d.get('discovery_seconds', 'nan'))" \
    >> "$tmp/rows"
}
echo "== Lock-step, UDP against shared memory, $rounds rounds alternated =="
for r in $(seq 1 "$rounds"); do
  for t in udp shm; do
    run_one "N=5,K=1" "$t" --duration 0.05
    run_one "N=50,K=25" "$t" "$tmp/ring50.yaml" --agents-per-process 25 --scheme implicit
  done
done
python3 - "$tmp/rows" <<'PY'
import statistics, sys
rows = {}
for line in open(sys.argv[1]):
    name, t, rate, disc = line.split()
    rows.setdefault((name, t), []).append((float(rate), float(disc)))
print("%-10s %-4s %26s %8s %8s %14s" % ("run", "via", "periods/s (each round)", "median", "vs udp", "discovery [s]"))
for name in ("N=5,K=1", "N=50,K=25"):
    base = statistics.median(r for r, _ in rows[(name, "udp")])
    for t in ("udp", "shm"):
        rates = [r for r, _ in rows[(name, t)]]
        print("%-10s %-4s %26s %8.0f %8.2f %14.2f" % (name, t, " ".join("%.0f" % x for x in rates),
              statistics.median(rates), statistics.median(rates) / base, statistics.median(d for _, d in rows[(name, t)])))
PY
echo "== SIGKILL of a whole run (orchestrator and agents) with shared memory =="
"$BIN/ftc" run --duration 3 --out "$tmp/killed" --no-progress --quiet >/dev/null 2>&1 &
orch=$!
for _ in $(seq 1 100); do [ -s "$tmp/killed/records/leader.bin" ] && break; sleep 0.1; done
sleep 1
agents=$(pgrep -P "$orch" | tr '\n' ' ')
kill -9 "$orch" $agents
wait "$orch" 2>/dev/null || true
for p in $agents; do while kill -0 "$p" 2>/dev/null; do sleep 0.05; done; done
echo "left in /dev/shm: $(( $(ls /dev/shm | wc -l) - shm_before )) entries"
sleep 2.1  # a sweep leaves files younger than 2 s alone
start=$(date +%s.%N)
"$BIN/ftc" run --duration 0.01 --out "$tmp/next" --no-progress 2>&1 | grep -o "removed .* from /dev/shm" || true
echo "the next run (0.01 s of the paper's example) took $(python3 -c "print('%.2f' % ($(date +%s.%N) - $start))") s"
echo "/dev/shm entries before $shm_before, after $(ls /dev/shm | wc -l)"
