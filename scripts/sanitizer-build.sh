#!/usr/bin/env bash
# A Debug build under the sanitizers SANITIZERS (FTC_SANITIZE: address,undefined or thread) into
# BUILD_DIR, of BUILD_TARGETS (scripts/build.sh). Used by scripts/test.sh and scripts/tsan.sh.
#
# It is a unity build: each target's sources are compiled four to a translation unit, so the
# Fast DDS and Eigen headers are parsed a quarter as often. Measured on 2 cores for the ASan
# build's six unit-test targets: 11.9 CPU-minutes and 6.9 min one file at a time with make,
# 9.0 CPU-minutes and 4.7 min like this with Ninja. The sanitizers still name the original
# files and lines (the unity files #include them). Only the sanitizer builds are unity builds:
# clang-tidy reads build/'s compile_commands.json file by file.
# Usage: BUILD_DIR=DIR [BUILD_TARGETS="..."] scripts/sanitizer-build.sh SANITIZERS
set -euo pipefail
cd "$(dirname "$0")/.."
: "${1:?usage: scripts/sanitizer-build.sh address,undefined|thread}"
BUILD_TYPE=Debug scripts/build.sh -DFTC_SANITIZE="$1" -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=4
