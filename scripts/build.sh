#!/usr/bin/env bash
# Configures and builds into BUILD_DIR (default build/). Extra arguments go to cmake.
# Warnings are errors in every build: Debian 12 is the one supported platform, and the main job
# and the test suite share build/.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
# Ninja (ninja-build) for a new build directory: it compiles a target's files while the targets
# they link to are still building, where make waits target by target. A directory configured
# before keeps its generator (cmake refuses to change it).
generator=()
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
cmake -S . -B "$BUILD_DIR" "${generator[@]}" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" -DFTC_WERROR=ON "$@" >/dev/null
# BUILD_TARGETS (optional): only these targets and what they need, e.g. for a sanitizer gate.
# shellcheck disable=SC2086
cmake --build "$BUILD_DIR" -j"$(nproc)" ${BUILD_TARGETS:+--target $BUILD_TARGETS}
