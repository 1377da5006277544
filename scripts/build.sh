#!/usr/bin/env bash
# Configure and build in ./build (Release). Extra CMake options may be given
# in COSSERAT_CMAKE_OPTIONS, e.g. -DCOSSERAT_WARNINGS_AS_ERRORS=ON (as CI does).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck disable=SC2086
mkdir -p "$root/build"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release ${COSSERAT_CMAKE_OPTIONS:-} > "$root/build/configure.log" 2>&1 \
  || { cat "$root/build/configure.log"; exit 1; }
cmake --build "$root/build" -j "$(nproc)"
