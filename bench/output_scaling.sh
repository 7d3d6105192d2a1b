#!/usr/bin/env bash
# Peak memory, wall time and disk of runs and sweeps against their work (issue 33):
#   bash bench/output_scaling.sh [EXOZERO] [DURATIONS...]
# 1. For each duration D (default 10 600 3600), one itsmc run of scenarios/paper_scenario1.yaml
#    under /usr/bin/time -v with each output:
#      none        no --out: nothing written (the world and its online metrics alone)
#      csv         --out DIR, the default: itsmc.csv and human_only.csv at 1 kHz
#      hdf5        --out DIR --output-format hdf5: series.h5 at 1 kHz
#      hdf5_100hz  --out DIR --output-format hdf5 --output-period 0.01
#    one row each: D, output, the process's wall [s], the itsmc run's own wall [s] (the line the
#    program prints; the rest is the human-alone run, the summary and the report page) and its
#    ratio to that of `none`, peak RSS [MB] (time's "Maximum resident set size"), the
#    directory's size [MB] and its series files' [MB].
# 2. Sweeps of the scenario (its six controllers, 10 s each) over SWEEP_SUBJECTS (default 64)
#    sampled subjects, 2 threads: without kept series, and --keep-series at 100 Hz; and over 4
#    subjects --keep-series at 1 kHz: wall, peak RSS, series.h5 [MB] and per subject-run [MB].
# Directories are temporary, removed after.
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${1:-build/app/exozero}
shift || true
durations=("$@")
[ ${#durations[@]} -eq 0 ] && durations=(10 600 3600)
subjects=${SWEEP_SUBJECTS:-64}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

measure() {  # measure NAME CMD...: runs under time -v; sets wall (s) and rss (MB)
  local name=$1
  shift
  /usr/bin/time -v "$@" > "$tmp/stdout_$name" 2> "$tmp/time_$name"
  rss=$(awk -F: '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$tmp/time_$name")
  wall=$(awk '/Elapsed \(wall clock\)/ {n = split($NF, p, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + p[i]; printf "%.2f", s}' "$tmp/time_$name")
}
mb() { [ -e "$1" ] && du -sk "$1" | awk '{printf "%.1f", $1 / 1024}' || echo 0; }

printf '%-6s %-11s %9s %10s %9s %14s %10s %12s\n' "D [s]" "output" "wall [s]" "itsmc [s]" "/ none" "peak RSS [MB]" "dir [MB]" "series [MB]"
for d in "${durations[@]}"; do
  base=""
  for output in none csv hdf5 hdf5_100hz; do
    out="$tmp/run_${d}_$output"
    args=(run scenarios/paper_scenario1.yaml --controller itsmc --duration "$d" --no-plots)
    case $output in
      none) ;;
      csv) args+=(--out "$out") ;;
      hdf5) args+=(--out "$out" --output-format hdf5) ;;
      hdf5_100hz) args+=(--out "$out" --output-format hdf5 --output-period 0.01) ;;
    esac
    measure "run_${d}_$output" "$exe" "${args[@]}"
    own=$(awk '$1 == "itsmc" && $NF == "wall" {print $(NF-2)}' "$tmp/time_run_${d}_$output")
    [ -z "$base" ] && base=$own
    series=0
    if [ -d "$out" ]; then
      files=()
      for f in "$out"/*.csv "$out"/series.h5; do [ -e "$f" ] && files+=("$f"); done
      series=$(du -ck "${files[@]}" | awk '/total/ {printf "%.1f", $1 / 1024}')
    fi
    awk -v d="$d" -v o="$output" -v w="$wall" -v i="$own" -v b="$base" -v r="$rss" -v s="$(mb "$out")" -v c="$series" \
      'BEGIN { printf "%-6s %-11s %9.2f %10.1f %9.3f %14.1f %10.1f %12.1f\n", d, o, w, i, i / b, r, s, c }'
    rm -rf "$out"
  done
done

echo
printf '%-34s %9s %14s %12s %18s\n' "sweep" "wall [s]" "peak RSS [MB]" "series [MB]" "per run [MB]"
sweep() {  # sweep NAME SUBJECTS ARGS...
  local name=$1 n=$2
  shift 2
  local out="$tmp/$name"
  measure "$name" "$exe" sweep scenarios/paper_scenario1.yaml --subjects "$n" --threads 2 --out "$out" "$@"
  local series
  series=$(mb "$out/series.h5")
  # A job is the human alone and the six controllers: 7 runs per subject.
  awk -v nm="$name ($n subjects)" -v w="$wall" -v r="$rss" -v s="$series" -v n="$n" \
    'BEGIN { printf "%-34s %9.2f %14.1f %12.1f %18.3f\n", nm, w, r, s, s / (7 * n) }'
  rm -rf "$out"
}
sweep plain "$subjects"
sweep keep_series_100hz "$subjects" --keep-series --output-period 0.01
sweep keep_series_1khz 4 --keep-series
