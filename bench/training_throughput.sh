#!/usr/bin/env bash
# Training throughput of `exozero train` on this machine: environment steps (policy decisions,
# one per 10 ms policy period) and control periods (1 kHz world steps) per wall second, with
# 1 and 2 worker threads in one process and with 2 MPI ranks of 1 worker each, all on the same
# configuration (policies/aitsmc_default.train.yaml with 3 s episodes, validation off).
# Usage: bash bench/training_throughput.sh [UPDATES]   (default 8 updates per configuration)
# Prints one line per configuration and the ratios, measured in this one run.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/app/exozero ] || bash scripts/build.sh
updates=${1:-8}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The shipped configuration without validation (its own throughput only), steps per worker
# scaled so every configuration collects the same 600 decisions per update.
sed -e 's/^validation:.*/validation: {episodes: 0, every: 0}/' \
    -e 's/^checkpoint_every:.*/checkpoint_every: 0/' \
    -e "s|^  - \.\./scenarios/|  - $PWD/scenarios/|" \
    policies/aitsmc_default.train.yaml > "$tmp/base.yaml"
run() {  # name workers steps_per_worker [mpirun -np N]
  local name=$1 workers=$2 steps=$3; shift 3
  sed -e "s/^  workers:.*/  workers: $workers/" -e "s/^  steps_per_worker:.*/  steps_per_worker: $steps/" \
      "$tmp/base.yaml" > "$tmp/$name.yaml"
  local t0 t1
  t0=$(date +%s.%N)
  "$@" ./build/app/exozero train "$tmp/$name.yaml" --out "$tmp/out_$name" --updates "$updates" > /dev/null 2>&1
  t1=$(date +%s.%N)
  local steps_total
  steps_total=$(tail -1 "$tmp/out_$name/ppo.csv" | cut -d, -f2)
  python3 - "$name" "$steps_total" "$t0" "$t1" <<'PY'
import sys
name, steps, t0, t1 = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
wall = t1 - t0
print(f"{name:<22} {steps:>7} decisions in {wall:7.1f} s: {steps / wall:8.1f} decisions/s, "
      f"{10 * steps / wall:9.0f} control periods/s")
PY
  echo "$name $steps_total $t0 $t1" >> "$tmp/results"
}
echo "exozero train throughput, $updates updates x 600 decisions per configuration ($(nproc) cores)"
run threads_1 1 600
run threads_2 2 300
mpi=(mpirun -np 2 --oversubscribe)
[ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
run mpi_2_ranks 1 300 "${mpi[@]}"
python3 - "$tmp/results" <<'PY'
import sys
rate = {}
for line in open(sys.argv[1]):
    n, s, t0, t1 = line.split()
    rate[n] = int(s) / (float(t1) - float(t0))
print(f"speedup_2_threads={rate['threads_2'] / rate['threads_1']:.2f}")
print(f"speedup_2_mpi_ranks={rate['mpi_2_ranks'] / rate['threads_1']:.2f}")
PY
