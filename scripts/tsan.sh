#!/usr/bin/env bash
# ThreadSanitizer pass over the DDS threads: builds build-tsan, runs the bus test, a short
# lock-step run and a short real-time run (7 processes each) under TSan, and fails if any data race is reported. Reports
# inside Debian's uninstrumented libfastrtps/libstdc++ mutex bookkeeping ("unlock of an
# unlocked mutex", lock-order reports in Fast DDS's own code) are counted but not failures.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=build-tsan BUILD_TYPE=Debug scripts/build.sh -DFTC_SANITIZE=thread
logs=$(mktemp -d)
# exitcode=0: the known reports inside Debian's uninstrumented libraries would otherwise make every
# binary exit 66; data races are counted from the logs below instead.
export TSAN_OPTIONS="suppressions=$PWD/tests/tsan.supp halt_on_error=0 exitcode=0 log_path=$logs/tsan"
build-tsan/bin/ftc_bus_test
build-tsan/bin/ftc run --duration 0.003 --out "$logs/run" --no-progress --discovery-timeout 60
# Real time too: listeners evaluate the loops' predicates on Fast DDS's threads.
build-tsan/bin/ftc run --mode realtime --rate 200 --duration 0.3 --out "$logs/run-rt" --no-progress --discovery-timeout 60
races=$(cat "$logs"/tsan* 2>/dev/null | grep -c "WARNING: ThreadSanitizer: data race" || true)
other=$(cat "$logs"/tsan* 2>/dev/null | grep -c "WARNING: ThreadSanitizer" || true)
echo "tsan: $races data races, $other reports in all (logs in $logs)"
[ "$races" -eq 0 ]
