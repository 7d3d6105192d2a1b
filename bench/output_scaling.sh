#!/usr/bin/env bash
# Peak memory, wall time and disk of one run against its simulated duration (issue 33):
#   bash bench/output_scaling.sh [EXOZERO] [DURATIONS...]
# runs, for each duration D (default 10 600 3600),
#   /usr/bin/time -v EXOZERO run scenarios/paper_scenario1.yaml --controller itsmc --duration D --no-plots --out DIR
# and prints one row per run: D, wall [s], peak RSS [MB] (time's "Maximum resident set size"),
# the run directory's size [MB] and the itsmc CSV's [MB]. DIR is a temporary directory, removed after.
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${1:-build/app/exozero}
shift || true
durations=("$@")
[ ${#durations[@]} -eq 0 ] && durations=(10 600 3600)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-8s %10s %14s %12s %12s\n' "D [s]" "wall [s]" "peak RSS [MB]" "dir [MB]" "itsmc.csv [MB]"
for d in "${durations[@]}"; do
  out="$tmp/run_$d"
  /usr/bin/time -v "$exe" run scenarios/paper_scenario1.yaml --controller itsmc --duration "$d" --no-plots \
    --out "$out" > "$tmp/stdout_$d" 2> "$tmp/time_$d"
  rss=$(awk -F: '/Maximum resident set size/ {print $2}' "$tmp/time_$d")
  wall=$(awk '/Elapsed \(wall clock\)/ {print $NF}' "$tmp/time_$d")
  dir=$(du -sk "$out" | cut -f1)
  csv=$(du -k "$out/itsmc.csv" | cut -f1)
  awk -v d="$d" -v w="$wall" -v r="$rss" -v s="$dir" -v c="$csv" \
    'BEGIN { printf "%-8s %10s %14.1f %12.1f %12.1f\n", d, w, r / 1024, s / 1024, c / 1024 }'
  rm -rf "$out"
done
