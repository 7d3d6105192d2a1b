#!/usr/bin/env bash
# ThreadSanitizer over the threaded parts: core's parallelFor, PPO's rollout workers (learning)
# and sweeps / evaluations / training validation (scenarios), in build-tsan/. Not part of the
# README's test command. Reports in uninstrumented Debian libraries are suppressed
# (scripts/sanitizers/tsan.supp, libraries only); any other report fails the run.
#   bash scripts/tsan.sh            # the default selection below
#   bash scripts/tsan.sh -R Sweep   # another ctest -R selection
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEXOZERO_TSAN=ON -DEXOZERO_NATIVE=OFF -DEXOZERO_BUILD_BENCH=OFF \
  > build-tsan.cmake.log 2>&1 || { cat build-tsan.cmake.log; exit 1; }
cmake --build build-tsan -j"$jobs" --target test_core test_learning_ppo test_scenarios
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/sanitizers/tsan.supp"
if [ $# -eq 0 ]; then
  set -- -R 'Parallel|PpoDeterminism|PpoOptimizerThreads|PpoCheckpoint|PpoDivergence|Sweep|Evaluate|Training'
fi
ctest --test-dir build-tsan --output-on-failure -j1 --timeout 3000 "$@"
