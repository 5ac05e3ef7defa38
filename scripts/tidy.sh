#!/usr/bin/env bash
# clang-tidy (.clang-tidy: bugprone, performance, the naming convention) over every source
# file of ours outside the tests (core, config, io, dds, orchestrator and the executables'
# mains), with every finding an error. Needs a build directory's compile_commands.json
# (BUILD_DIR, default build). About 6 minutes on 2 cores: the dds and orchestrator files pull
# in Fast DDS's headers.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
mapfile -t files < <(git ls-files 'core/src/*.cc' 'config/src/*.cc' 'io/src/*.cc' 'dds/src/*.cc' \
  'orchestrator/src/*.cc' 'leader/*.cc' 'follower/*.cc' 'plant/*.cc' 'agents/*.cc')
if ! printf '%s\n' "${files[@]}" |
  xargs -P 2 -n 3 clang-tidy -p "$BUILD_DIR" --quiet --warnings-as-errors='*' 2> >(grep -v "warnings generated" >&2); then
  echo "tidy: clang-tidy found the problems above" >&2
  exit 1
fi
echo "tidy: ${#files[@]} files clean"
