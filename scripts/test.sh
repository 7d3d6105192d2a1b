#!/usr/bin/env bash
# The README's test command: install everything (the test-only packages too: chromium for the
# browser test, assimp-testmodels, python3-torch), build everything, run every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc 2>/dev/null || echo 2)"
