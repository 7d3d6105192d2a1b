#!/usr/bin/env bash
# The README's main job: install what is missing, build the exozero program (only it and the
# libraries it links), then compare the controllers (none, gravity, smc, itsmc, passivity, aitsmc)
# on the paper's scenario 1 co-simulated on the default subject. Prints the metrics table; writes
# runs/paper_scenario1/{summary.json,*.csv,table.txt,plots/,report.html}.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh exozero
time ./build/app/exozero compare scenarios/paper_scenario1.yaml --out runs/paper_scenario1 --threads 2
echo "open runs/paper_scenario1/report.html in a browser (offline) for the tables, plots and the 3D viewer"
