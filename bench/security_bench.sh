#!/usr/bin/env bash
# The cost of DDS Security (docs/security.md): lock-step periods/s and discovery time of the
# paper's example, plain and with `--secure` (PKI-DH, access control, AES-GCM on payloads and
# whole RTPS messages), alternated run by run so that both see the same machine. Both over UDP
# (a secure run is udp under --transport auto), so that the difference is security's alone.
# Usage: bench/security_bench.sh BIN_DIR [ROUNDS]
set -euo pipefail
BIN=$1
rounds=${2:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$BIN/ftc" security init "$tmp/keys" >/dev/null
echo "== DDS Security: lock-step, paper example, 10001 periods, loopback; alternated, $rounds rounds =="
printf "%-8s %-8s %12s %14s\n" round mode periods/s "discovery [s]"
for r in $(seq 1 "$rounds"); do
  for mode in plain secure; do
    extra=(--transport udp)
    [ "$mode" = secure ] && extra=(--secure "$tmp/keys")
    out="$tmp/$mode-$r"
    "$BIN/ftc" run --duration 0.1 --out "$out" --no-progress "${extra[@]}" >/dev/null 2>&1 || true
    python3 - "$out/summary.json" "$r" "$mode" <<'PY' | tee -a "$tmp/rows"
import json, sys
s = json.load(open(sys.argv[1]))
d = s["distributed"]
rate = "incomplete" if s["partial"] else "%.0f" % d["periods_per_second"]
print("%-8s %-8s %12s %14.2f" % (sys.argv[2], sys.argv[3], rate, d["discovery_seconds"]))
PY
  done
done
python3 - "$tmp/rows" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
med = {m: statistics.median(float(r[2]) for r in rows if r[1] == m and r[2] != "incomplete") for m in ("plain", "secure")}
disc = {m: statistics.median(float(r[3]) for r in rows if r[1] == m) for m in ("plain", "secure")}
print("median: plain %.0f periods/s, secure %.0f periods/s: secure/plain = %.2f; discovery %.2f s vs %.2f s"
      % (med["plain"], med["secure"], med["secure"] / med["plain"], disc["plain"], disc["secure"]))
PY
