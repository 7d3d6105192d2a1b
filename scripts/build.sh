#!/usr/bin/env bash
# Configures build/ (Release) and builds the given targets, or everything when none is given:
#   bash scripts/build.sh            every library, program, test and benchmark (scripts/test.sh)
#   bash scripts/build.sh exozero    the program and the libraries it links (scripts/main.sh)
# Extra CMake options: EXOZERO_CMAKE_ARGS="-DEXOZERO_NATIVE=OFF" bash scripts/build.sh
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
args=(-DCMAKE_BUILD_TYPE=Release)
# shellcheck disable=SC2206
[ -n "${EXOZERO_CMAKE_ARGS:-}" ] && args+=(${EXOZERO_CMAKE_ARGS})
cmake -S . -B build "${args[@]}" > build.cmake.log 2>&1 || { cat build.cmake.log; exit 1; }
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j"$jobs" "${targets[@]}"
