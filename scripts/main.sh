#!/usr/bin/env bash
# The README's main job: install what is missing, build, run the paper-scenario controller
# comparison on the default subject. Until the co-simulation comparison exists, it replays the
# paper's scenario-1 initial state on the exo alone (seed-dh, gravity compensation) and prints a
# summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/app/exozero exo-sim --exo seed-dh --q 0.4,0.4,-0.1,-0.1,0.1 --qdot -0.4,0.6,-1.5,-1.5,1 \
  --duration 3 --controller gravity
