#!/usr/bin/env bash
# How much compliant tendons move the straps' metrics (docs/models.md, "Compliant tendons"): the
# same `exozero compare` with human.tendon rigid (the default) and compliant, for paper scenario 1
# and the 1 Hz elbow sinusoid; prints ISE and cuff RMS / peak per controller and the changes.
#   bash bench/human_model/tendon_metrics.sh [OUT_DIR]   (default /tmp/exozero_tendon_metrics)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-/tmp/exozero_tendon_metrics}
exe=build/app/exozero
for sc in paper_scenario1 elbow_sinusoid_1hz; do
  "$exe" compare "scenarios/$sc.yaml" --out "$out/$sc/rigid" --threads 2 > /dev/null
  "$exe" compare "scenarios/$sc.yaml" --out "$out/$sc/compliant" --threads 2 --set human.tendon=compliant > /dev/null
  echo "## $sc"
  /usr/bin/python3 bench/human_model/tendon_metrics.py "$out/$sc/rigid/summary.json" "$out/$sc/compliant/summary.json"
done
