#!/usr/bin/env bash
# The whole test suite: installs dependencies, checks the C++ formatting, builds with warnings
# as errors, runs clang-tidy over core, config and io (scripts/tidy.sh), runs every ctest (unit, DDS integration on loopback), then the unit tests again
# under ASan + UBSan, then the ThreadSanitizer gate (scripts/tsan.sh: a planted race must be
# seen, and the DDS threads of a lock-step and a real-time run must report nothing).
# Set FTC_SKIP_SANITIZERS=1 to skip both sanitizer passes.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/check-format.sh
BUILD_DIR=build scripts/build.sh
BUILD_DIR=build scripts/tidy.sh
(cd build && ctest --output-on-failure --timeout 600 -j1)
if [ "${FTC_SKIP_SANITIZERS:-0}" != "1" ]; then
  BUILD_DIR=build-asan BUILD_TYPE=Debug scripts/build.sh -DFTC_WERROR=ON -DFTC_SANITIZE=address,undefined
  (cd build-asan && UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
     ctest --output-on-failure --timeout 900 -L unit -j2)
  scripts/tsan.sh
fi
