#!/usr/bin/env bash
# Issue 15 item 7: `sweep` and `evaluate` over 2 Open MPI ranks write the same summary.json as one
# process (byte for byte), and every job file exists once; `tune` over 2 ranks evaluates the same
# points with the same objectives and ends on the same tuned values as one process.
# Usage: mpi_experiments.sh EXOZERO MPIEXEC SOURCE_DIR
set -euo pipefail
bin=$1 mpiexec=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi() { "$mpiexec" --allow-run-as-root --oversubscribe -np 2 "$@"; }
export OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none
sweep=(sweep "$src/scenarios/elbow_sinusoid_1hz.yaml" --subjects 3 --seed 7 --duration 0.3 --controllers none,itsmc)
"$bin" "${sweep[@]}" --out "$work/sweep1" > /dev/null 2>&1
mpi "$bin" "${sweep[@]}" --out "$work/sweep2" > "$work/sweep2.log" 2>&1 || { cat "$work/sweep2.log"; exit 1; }
cmp "$work/sweep1/summary.json" "$work/sweep2/summary.json"
cmp "$work/sweep1/subjects.csv" "$work/sweep2/subjects.csv"
test "$(ls "$work/sweep2/checkpoints" | wc -l)" -eq 3
# Rank 0's report pass found every job done by the ranks' shares (none left to run).
grep -q 'sweep: 3 jobs (3 from checkpoints)' "$work/sweep2.log" || { cat "$work/sweep2.log"; exit 1; }
eval=(evaluate --scenarios "$src/scenarios/paper_scenario2.yaml" --subjects 3 --seed 9001 --no-presets --duration 0.3
      --controllers none,itsmc)
"$bin" "${eval[@]}" --out "$work/eval1" > /dev/null 2>&1
mpi "$bin" "${eval[@]}" --out "$work/eval2" > "$work/eval2.log" 2>&1 || { cat "$work/eval2.log"; exit 1; }
cmp "$work/eval1/summary.json" "$work/eval2/summary.json"
test "$(ls "$work/eval2/jobs" | wc -l)" -eq 3
# The report is printed once (by rank 0).
test "$(grep -c 'wrote ' "$work/eval2.log")" -eq 1
tune=(tune --controller smc --evaluations 9 --subjects 2 --duration 0.3 --lambda 4
      --scenarios "$src/scenarios/paper_scenario1.yaml,$src/scenarios/paper_scenario2.yaml")
"$bin" "${tune[@]}" --out "$work/tune1" > /dev/null 2>&1
mpi "$bin" "${tune[@]}" --out "$work/tune2" > "$work/tune2.log" 2>&1 || { cat "$work/tune2.log"; exit 1; }
# The search state and every evaluated point (params, objective, per-run records) agree exactly;
# tune.json differs only in its date and command line.
/usr/bin/python3 - "$work/tune1" "$work/tune2" <<'PY'
import json, sys
a, b = (json.load(open(d + "/tune_state.json")) for d in sys.argv[1:3])
assert len(a["points"]) == 9, len(a["points"])
for k in ("points", "cmaes", "generations", "signature"):
    assert a[k] == b[k], "tune_state.json key %s differs between 1 and 2 ranks" % k
ta, tb = (json.load(open(d + "/tuned.json")) for d in sys.argv[1:3])
assert ta["params"] == tb["params"], (ta["params"], tb["params"])
PY
test "$(grep -c '^tune smc: J' "$work/tune2.log")" -eq 1
echo "sweep, evaluate and tune: 2 MPI ranks give the numbers of one process"
