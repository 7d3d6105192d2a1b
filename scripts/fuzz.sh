#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/README.md) in build-fuzz/ and runs each for
# FUZZ_SECONDS (default 60) from its corpus, new inputs in build-fuzz/tests/fuzz/work_<target>,
# crashes in build-fuzz/tests/fuzz/crash-*. Installs clang and libclang-rt-14-dev if missing
# (Debian packages; not needed by the README's two commands). Prints inputs run per target.
#   FUZZ_SECONDS=300 bash scripts/fuzz.sh [target...]
#   EXOZERO_FUZZ_DIFFERENTIAL=/tmp/diff bash scripts/fuzz.sh fuzz_scenario_loader
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || {
    echo "fuzz: installing $p"; apt-get install -y -qq --no-install-recommends "$p"; }
done
jobs=$(nproc 2>/dev/null || echo 2)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_scenario_loader fuzz_subject_loader fuzz_exo_params
                                     fuzz_training_config fuzz_policy_file fuzz_mesh_import)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DEXOZERO_FUZZ=ON -DEXOZERO_BUILD_BENCH=OFF \
  > build-fuzz.cmake.log 2>&1 || { cat build-fuzz.cmake.log; exit 1; }
cmake --build build-fuzz -j"$jobs" --target "${targets[@]}"
cd build-fuzz/tests/fuzz
for t in "${targets[@]}"; do
  corpus=$(sed -n "s/.*NAME $t .*CORPUS \([a-z_]*\).*/\1/p" ../../../tests/fuzz/CMakeLists.txt)
  mkdir -p "work_$t"
  log="fuzz_$t.log"
  ./"$t" -max_total_time="${FUZZ_SECONDS:-60}" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
    -dict=../../../tests/fuzz/yaml.dict -print_final_stats=1 "work_$t" "../../../tests/fuzz/$corpus" \
    > "$log" 2>&1 || { echo "fuzz: $t FOUND A FAILURE (see build-fuzz/tests/fuzz/$log)"; tail -30 "$log"; exit 1; }
  echo "fuzz: $t: $(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}') inputs in ${FUZZ_SECONDS:-60} s, no failure"
done
