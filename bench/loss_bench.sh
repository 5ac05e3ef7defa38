#!/usr/bin/env bash
# Lock-step under datagram loss (`ftc run --network loss=P`, the lossy transport; docs/dds.md,
# "Loss"): periods/s of the paper's example, the configurations alternated round by round.
#   lossless: no model, over UDP as the others (--transport udp; loopback: heartbeat 0.1 s,
#             nothing is ever lost);
#   repair:   a model that loses nothing (loss=1e-12) but switches lock-step to best effort and
#             the agents' own resends (a period that waits 0.5 ms writes its last samples
#             again), i.e. what a real network costs when nothing is lost;
#   1 %, 5 %, 10 %: the model losing that fraction of every process's datagrams.
# Usage: bench/loss_bench.sh BIN_DIR [ROUNDS]
set -euo pipefail
BIN=$1
rounds=${2:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "== Lock-step under loss: paper example, 3001 periods, loopback, $rounds rounds alternated =="
for r in $(seq 1 "$rounds"); do
  for cfg in lossless repair 0.01 0.05 0.1; do
    args=()
    case $cfg in lossless) args=(--transport udp) ;; repair) args=(--network loss=1e-12) ;; *) args=(--network "loss=$cfg,seed=$r") ;; esac
    out="$tmp/$cfg-$r"
    "$BIN/ftc" run --duration 0.03 --out "$out" --no-progress "${args[@]}" >/dev/null 2>&1 || true
    echo "$cfg $(python3 "$(dirname "$0")/run_figures.py" "$out")" >> "$tmp/rows"
  done
done
python3 - "$tmp/rows" <<'PY'
import statistics, sys
rows, resent = {}, {}
for line in open(sys.argv[1]):
    cfg, rate, resends = line.split()
    rows.setdefault(cfg, []).append(float(rate))
    resent.setdefault(cfg, []).append(int(resends))
med = {k: statistics.median(v) for k, v in rows.items()}
print("%-10s %28s %8s %14s %12s %10s" % ("config", "periods/s (each round)", "median", "vs lossless", "vs repair",
                                         "resends"))
names = {"lossless": "lossless", "repair": "repair", "0.01": "1 % loss", "0.05": "5 % loss", "0.1": "10 % loss"}
for k in ("lossless", "repair", "0.01", "0.05", "0.1"):
    print("%-10s %28s %8.0f %14.2f %12.2f %10d" % (names[k], " ".join("%.0f" % x for x in rows[k]), med[k],
                                                    med[k] / med["lossless"], med[k] / med["repair"],
                                                    statistics.median(resent[k])))
print("targets (issue 13): 1 % loss >= 0.50 and 10 % loss >= 0.20 of the lossless rate")
PY
