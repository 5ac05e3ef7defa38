#!/usr/bin/env bash
# ThreadSanitizer gate over the DDS threads (run by scripts/test.sh, so in CI):
#  1. the gate's own check: a race planted on a Fast DDS delivery thread must be reported,
#     with its frame above Fast DDS's (tests/tsan.supp suppresses no race, only named Fast DDS
#     functions' lock bookkeeping that this TSan cannot see; the file says why);
#  2. the bus test, a 7-process lock-step run (lossless, and losing 5 % of its datagrams, which
#     the agents resend), a 7-process real-time run, both again with the
#     followers in agent hosts (several agents on one participant, delivering inside the
#     process) and a 2-thread `ftc verify` must report no data race, and nothing at all that
#     tests/tsan.supp does not name.
set -euo pipefail
cd "$(dirname "$0")/.."
# Only what the gate runs: the planted race, the bus test, ftc and the agents it starts.
BUILD_TARGETS="ftc_tsan_planted_race ftc_bus_test ftc ftc-leader ftc-follower ftc-plant ftc-agents" \
  BUILD_DIR=build-tsan scripts/sanitizer-build.sh thread
logs=$(mktemp -d)
export TSAN_OPTIONS="suppressions=$PWD/tests/tsan.supp halt_on_error=0 exitcode=0 history_size=4"

# 1. The planted race.
TSAN_OPTIONS="$TSAN_OPTIONS log_path=$logs/planted" build-tsan/bin/ftc_tsan_planted_race
planted=$(cat "$logs"/planted* 2>/dev/null || true)
if ! grep -q "WARNING: ThreadSanitizer: data race" <<<"$planted" ||
   ! grep -q "PlantedRaceOnDeliveryThread" <<<"$planted" || ! grep -q "eprosima::" <<<"$planted"; then
  echo "tsan: the planted race on a Fast DDS delivery thread was NOT reported: the gate is blind (logs in $logs)" >&2
  exit 1
fi
echo "tsan: the planted race on a delivery thread is reported (the gate sees ftc's frames under Fast DDS's)"

# 2. ftc's own threads.
# Lock-step runs go over UDP (--transport udp), though shared memory is their default: Fast DDS's
# shared-memory transport synchronises through robust mutexes and buffer reference counts in
# segments that several processes map, which TSan cannot see from one process. Over shared
# memory this gate reported 13 races, every one in libfastrtps's SHM transport
# (SharedMemTransport::copy_to_shared_buffer, a memset of a recycled buffer and
# pthread_mutex_timedlock on a port segment's mutex, the last two in stripped frames that a
# suppression cannot name). ftc's threads and locks are the same over either transport.
export TSAN_OPTIONS="$TSAN_OPTIONS log_path=$logs/tsan"
build-tsan/bin/ftc_bus_test >"$logs/bus.out" 2>&1 || { cat "$logs/bus.out"; exit 1; }
build-tsan/bin/ftc run --duration 0.003 --transport udp --out "$logs/run" --no-progress --discovery-timeout 60 \
  >"$logs/run.out" 2>&1 ||
  { cat "$logs/run.out"; exit 1; }
# Lock-step where datagrams are lost: best effort, and each agent's watcher resends while the
# delivering threads step (LockstepDriver).
build-tsan/bin/ftc run --duration 0.003 --network loss=5%,seed=1 --out "$logs/run-lossy" --no-progress \
  --discovery-timeout 60 >"$logs/run-lossy.out" 2>&1 || { cat "$logs/run-lossy.out"; exit 1; }
# Real time too: listeners evaluate the loops' predicates on Fast DDS's threads.
build-tsan/bin/ftc run --mode realtime --rate 200 --duration 0.3 --out "$logs/run-rt" --no-progress \
  --discovery-timeout 60 >"$logs/run-rt.out" 2>&1 || { cat "$logs/run-rt.out"; exit 1; }
# Agent hosts: agents of one process share the bus, deliver to each other on the writer's
# thread, and in real time one thread serves several followers' loops.
build-tsan/bin/ftc run --duration 0.003 --agents-per-process 3 --transport udp --out "$logs/run-hosts" --no-progress \
  --discovery-timeout 60 >"$logs/run-hosts.out" 2>&1 || { cat "$logs/run-hosts.out"; exit 1; }
build-tsan/bin/ftc run --mode realtime --rate 200 --duration 0.3 --agents-per-process 3 --out "$logs/run-rt-hosts" \
  --no-progress --discovery-timeout 60 >"$logs/run-rt-hosts.out" 2>&1 || { cat "$logs/run-rt-hosts.out"; exit 1; }
# ftc verify's batched engine: its worker threads share the block counter and the results.
build-tsan/bin/ftc verify --samples 40 --duration 0.05 --max-magnitude 3e3 --threads 2 --explain 0 \
  --out "$logs/verify" --quiet >"$logs/verify.out" 2>&1 || { cat "$logs/verify.out"; exit 1; }
races=$(cat "$logs"/tsan* 2>/dev/null | grep -c "WARNING: ThreadSanitizer: data race" || true)
reports=$(cat "$logs"/tsan* 2>/dev/null | grep -c "WARNING: ThreadSanitizer" || true)
echo "tsan: $races data races, $reports reports in all (logs in $logs)"
if [ "$reports" -ne 0 ]; then
  # Each report's first frame above the sanitizer's interceptor, to add a named suppression
  # (a Fast DDS function) or fix ftc.
  cat "$logs"/tsan* | grep -A3 "WARNING: ThreadSanitizer" | grep -E "^\s+#1 " | sed 's/ (.*//' | sort | uniq -c >&2
  # The head of every report, so that a CI log alone says what kind each one is.
  cat "$logs"/tsan* | grep -A12 "WARNING: ThreadSanitizer" >&2
  exit 1
fi
rm -rf "$logs"
