#!/usr/bin/env bash
# The world's speed table (simulated seconds per wall second, one core, per configuration, with
# its error against a tight reference). Builds first if needed. Usage: bash bench/world.sh [--json]
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/app/exozero ] || bash scripts/build.sh
exec ./build/app/exozero bench world "$@"
