#!/usr/bin/env bash
# Installs dependencies, builds, and runs the main job: the orchestrator on the paper's
# example (leader, 5 followers and the plant as separate processes over DDS on localhost).
# Extra arguments go to `ftc run` (e.g. --protocol non-autonomous, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
BUILD_DIR=build scripts/build.sh
exec build/bin/ftc run "$@"
