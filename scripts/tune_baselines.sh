#!/usr/bin/env bash
# The common tuning protocol (issue 15 item 4, docs/controllers.md "Tuned baselines") for every fixed-gain
# baseline: smc, itsmc, the fixed gains of aitsmc, passivity. Same objective, same budget (200
# evaluations), same training population (8 subjects of population seed 1000) x the two paper
# scenarios, 4 s per run, under each scenario's defaults (realistic sensors and nominal-model
# errors). Each tune resumes from OUT/<controller>/tune_state.json when run again.
#
#   bash scripts/tune_baselines.sh                 # all four, into runs/tune/<controller>/
#   OUT=runs/tune2 THREADS=2 bash scripts/tune_baselines.sh itsmc passivity
#   INSTALL=1 bash scripts/tune_baselines.sh       # also copy each tuned.json to control/tuned/
#
# Cost: one tune is 200 x 16 runs of 4 s (~1 h of CPU here). After INSTALL=1, rebuild: the
# registry compiles control/tuned/*.json in; tests/control/test_tuned_defaults.cpp then asks for
# the parameter structs' compiled defaults (control/sliding_mode.h, control/passivity.h) to be set
# to the same numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
EXOZERO=${EXOZERO:-build/app/exozero}
OUT=${OUT:-runs/tune}
THREADS=${THREADS:-2}
controllers=("$@")
[ ${#controllers[@]} -eq 0 ] && controllers=(smc itsmc aitsmc passivity)
[ -x "$EXOZERO" ] || { echo "tune_baselines.sh: $EXOZERO not found; build first (bash scripts/build.sh)" >&2; exit 1; }
for c in "${controllers[@]}"; do
  "$EXOZERO" tune --controller "$c" --evaluations 200 --subjects 8 --seed 1000 \
    --scenarios scenarios/paper_scenario1.yaml,scenarios/paper_scenario2.yaml --duration 4 \
    --search-seed 1 --threads "$THREADS" --out "$OUT/$c"
  if [ "${INSTALL:-0}" = 1 ]; then
    cp "$OUT/$c/tuned.json" "control/tuned/$c.json"
    echo "tune_baselines.sh: control/tuned/$c.json updated"
  fi
done
