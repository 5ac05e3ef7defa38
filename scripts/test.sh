#!/usr/bin/env bash
# The whole test suite: installs dependencies, checks the C++ formatting, builds with warnings
# as errors, runs clang-tidy over every source file outside the tests (scripts/tidy.sh), runs every
# ctest (unit, DDS integration on loopback), then the unit tests again
# under ASan + UBSan, then the ThreadSanitizer gate (scripts/tsan.sh: a planted race must be
# seen, and the DDS threads of a lock-step and a real-time run must report nothing).
# Set FTC_SKIP_SANITIZERS=1 to skip both sanitizer passes.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each phase says how long it took, so a slow CI run shows where its time went.
phase() {
  local name=$1 start=$SECONDS
  shift
  "$@"
  echo "test.sh: $name took $((SECONDS - start)) s"
}
phase "install-deps" scripts/install-deps.sh
phase "format check" scripts/check-format.sh
BUILD_DIR=build phase "build" scripts/build.sh
BUILD_DIR=build phase "clang-tidy" scripts/tidy.sh
# In CI (CI=true, as .ci/run has it) a skipped integration test fails its file
# (tests/integration/ftc_it.py main): CI runs as root with every package, so nothing may skip.
if [ "${CI:-}" = "true" ]; then export FTC_FAIL_ON_SKIP=${FTC_FAIL_ON_SKIP:-1}; fi
phase "ctest" bash -c 'cd build && ctest --output-on-failure --timeout 600 -j1'
if [ "${FTC_SKIP_SANITIZERS:-0}" != "1" ]; then
  # The unit-labelled test binaries only: the rest (mains, benches, DDS tests) is not run here.
  # A unity build (scripts/sanitizer-build.sh): about a quarter less compiler work.
  BUILD_TARGETS="ftc_core_test ftc_config_test ftc_io_test ftc_dds_test ftc_no_alloc_test ftc_orchestrator_test" \
    BUILD_DIR=build-asan phase "ASan/UBSan build" scripts/sanitizer-build.sh address,undefined
  phase "ASan/UBSan unit tests" bash -c 'cd build-asan && UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure --timeout 900 -L unit -j2'
  # A unit-test binary missing from that list would drop its tests from this pass unseen.
  units() { (cd "$1" && ctest -N -L unit | sed -n 's/^Total Tests: //p'); }
  if [ "$(units build)" != "$(units build-asan)" ]; then
    echo "test.sh: build/ has $(units build) unit tests, build-asan/ $(units build-asan): add the missing" \
      "unit-test target to the ASan build's list" >&2
    exit 1
  fi
  phase "ThreadSanitizer gate" scripts/tsan.sh
fi
echo "test.sh: everything passed in $SECONDS s"
