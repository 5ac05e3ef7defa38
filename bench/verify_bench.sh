#!/usr/bin/env bash
# ftc verify's engine: agent-steps/s of the batched engine (B = 1, 64, 1024, 16384; 1 and 2
# threads; forward Euler and the implicit scheme) beside the scalar simulator, and a numpy
# implementation of the same Euler step as the outside reference, in one run.
# Usage: bench/verify_bench.sh [BIN_DIR] [agent-steps per measurement]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/bin}
WORK=${2:-1e8}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$BIN/ftc" simulate --duration 0.001 --out "$tmp/g" --quiet
echo "== batched engine (ftc-bench-batch) =="
"$BIN/ftc-bench-batch" "$WORK" | tee "$tmp/ftc.txt"
echo "== numpy reference, one core (python3-numpy) =="
/usr/bin/python3 bench/numpy_batch.py "$tmp/g/summary.json" 1024 16384 | tee "$tmp/np.txt"
best_np=$(awk '{print $4}' "$tmp/np.txt" | sort -g | tail -1)
awk -v np="$best_np" '$1 == "euler" && $2 >= 1024 && $3 == 2 {
  printf "euler B=%s 2 threads: %.3e agent-steps/s = %.1fx numpy (best numpy %.3e)\n", $2, $4, $4 / np, np }' "$tmp/ftc.txt"
