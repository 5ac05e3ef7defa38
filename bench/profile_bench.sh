#!/usr/bin/env bash
# Lock-step under Fast DDS XML profiles (docs/dds.md, "XML profiles"): periods/s and discovery
# time of the paper's example with ftc's UDP transport (--transport udp, 127.0.0.1) against
# deploy/profiles/shm.xml (shared memory, UDP on 127.0.0.1 for discovery), rounds alternated.
# Everything stays on this machine: both configurations whitelist 127.0.0.1 only.
# Usage: bench/profile_bench.sh BIN_DIR [ROUNDS]
set -euo pipefail
BIN=$1
rounds=${2:-3}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
shm_before=$(ls /dev/shm | wc -l)
echo "== Lock-step under XML profiles: paper example, 5001 periods, $rounds rounds alternated =="
for r in $(seq 1 "$rounds"); do
  for cfg in ftc-udp shm; do
    out="$tmp/$cfg-$r"
    if [ "$cfg" = shm ]; then
      FASTRTPS_DEFAULT_PROFILES_FILE="$here/../deploy/profiles/shm.xml" \
        "$BIN/ftc" run --duration 0.05 --out "$out" --no-progress --quiet >/dev/null 2>&1 || true
    else
      "$BIN/ftc" run --transport udp --duration 0.05 --out "$out" --no-progress --quiet >/dev/null 2>&1 || true
    fi
    python3 -c "
import json
s = json.load(open('$out/summary.json'))
d = s.get('distributed', {})
print('$cfg', 'nan' if s['partial'] else d['periods_per_second'], d.get('discovery_seconds', 'nan'))" >> "$tmp/rows"
  done
done
python3 - "$tmp/rows" <<'PY'
import statistics, sys
rows = {}
for line in open(sys.argv[1]):
    cfg, rate, disc = line.split()
    rows.setdefault(cfg, []).append((float(rate), float(disc)))
print("%-8s %26s %8s %10s %16s" % ("config", "periods/s (each round)", "median", "vs ftc", "discovery [s]"))
base = statistics.median(r for r, _ in rows["ftc-udp"])
for k in ("ftc-udp", "shm"):
    rates = [r for r, _ in rows[k]]
    print("%-8s %26s %8.0f %10.2f %16.2f" % (k, " ".join("%.0f" % x for x in rates), statistics.median(rates),
                                           statistics.median(rates) / base, statistics.median(d for _, d in rows[k])))
PY
echo "/dev/shm entries before $shm_before, after $(ls /dev/shm | wc -l)"
