#!/usr/bin/env bash
# The whole test suite (core, meshes, exo, human, coupling/world, control, learning, scenarios,
# app) under AddressSanitizer + UndefinedBehaviorSanitizer, in its own build tree build-asan/.
# Not part of the README's test command (it takes far longer: the build alone is ~1 h on 2 busy
# cores, the suite ~3x the normal one). Any report fails the run (halt_on_error); leak reports
# are suppressed only for uninstrumented Debian libraries (scripts/sanitizers/lsan.supp).
#   bash scripts/sanitize.sh                # build + every test
#   bash scripts/sanitize.sh -R 'YamlStrict' # build + the tests ctest -R selects
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEXOZERO_SANITIZE=ON -DEXOZERO_NATIVE=OFF -DEXOZERO_BUILD_BENCH=OFF \
  > build-asan.cmake.log 2>&1 || { cat build-asan.cmake.log; exit 1; }
cmake --build build-asan -j"$jobs"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitizers/lsan.supp:print_suppressions=0"
# Open MPI's launcher-less start-up probes the machine; it needs this under a sanitizer too.
export OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none
ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 3000 -LE mpi "$@"
# The MPI cases (label mpi) on their own, with full malloc stacks: Open MPI's own leaks are suppressed by
# library name (lsan.supp), and the fast unwinder stops at Open MPI's frame-pointer-less frames,
# so without this their stacks would not show the library (slower, hence only here).
ASAN_OPTIONS="$ASAN_OPTIONS:fast_unwind_on_malloc=0" \
  ctest --test-dir build-asan --output-on-failure -j1 --timeout 3000 -L mpi "$@"
