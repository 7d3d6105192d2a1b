#!/usr/bin/env bash
# Side-by-side benchmark of the learning library against the same network and PPO update in
# PyTorch (bench/ppo_vs_pytorch.py), in one run on this machine:
#   - inference latency of one decision (W = 16 frames, 20 inputs, LSTM hidden 32, attention)
#   - one full PPO update (8192 windows, 10 epochs, minibatch 256), fp32 and fp64
# for exozero's native-CPU build (-march=native) and its portable build (SSE2 in Eigen).
# python3-torch and OpenBLAS are installed here for the benchmark only (apt-get); they are never
# a dependency of exozero. Ends with the lines
#   speedup_vs_pytorch_inference=<ratio>   (PyTorch's best inference / exozero Policy::act, fp64)
#   speedup_vs_pytorch=<ratio>             (full update, fp32 both, native build)
#   speedup_vs_pytorch_default=<ratio>     (full update on the path `exozero train` takes after
#                                           the README's build: native build (EXOZERO_NATIVE=ON by
#                                           default), fp32 (ppo.precision's default); PyTorch fp32,
#                                           its own default)
# Environment: TORCH_THREADS="1 2" to try more PyTorch thread counts (best is used; default 1,
# the fastest setting measured for this network), PEAK_FP32/PEAK_FP64 [GFLOP/s per core],
# CLOCK=cpu|wall for the headline ratios (default cpu: process CPU time of single-threaded runs,
# which does not count time the process waited for a core on a shared machine; wall-clock
# numbers are printed too).
# Reuse an existing run's measurements without re-running: SUMMARY_ONLY=1.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=/usr/bin/python3
if ! "$PY" -c "import torch" 2>/dev/null; then
  echo "installing python3-torch and OpenBLAS for the benchmark only" >&2
  apt-get install -y --no-install-recommends python3-torch libopenblas0-pthread >&2
fi
if ! dpkg -s libopenblas0-pthread >/dev/null 2>&1; then
  apt-get install -y --no-install-recommends libopenblas0-pthread >&2
fi
TORCH_THREADS=${TORCH_THREADS:-1}
CLOCK=${CLOCK:-cpu}   # cpu or wall: the clock of the headline ratios
PEAK_FP32=${PEAK_FP32:-233}
PEAK_FP64=${PEAK_FP64:-117}
out=build-bench
mkdir -p "$out"
if [ -z "${SUMMARY_ONLY:-}" ]; then
for flavour in native portable; do
  native=OFF
  [ "$flavour" = native ] && native=ON
  cmake -S . -B "$out/$flavour" -DCMAKE_BUILD_TYPE=Release -DEXOZERO_NATIVE=$native \
        -DEXOZERO_BUILD_TESTS=OFF > "$out/$flavour.cmake.log" 2>&1 || { cat "$out/$flavour.cmake.log"; exit 1; }
  cmake --build "$out/$flavour" -j2 --target bench_learning > "$out/$flavour.build.log" 2>&1 \
    || { tail -50 "$out/$flavour.build.log"; exit 1; }
  echo "running exozero bench_learning ($flavour)" >&2
  "$out/$flavour/bench/learning/bench_learning" --benchmark_format=json \
    --benchmark_out="$out/$flavour.json" --benchmark_out_format=json > /dev/null
done
echo "running PyTorch (threads: $TORCH_THREADS, BLAS: $(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3))" >&2
: > "$out/torch.txt"
for t in $TORCH_THREADS; do
  OPENBLAS_NUM_THREADS=$t OMP_NUM_THREADS=$t "$PY" bench/ppo_vs_pytorch.py "$t" >> "$out/torch.txt"
done
fi
"$PY" - "$out" "$PEAK_FP32" "$PEAK_FP64" "$CLOCK" <<'PYEOF'
import json, sys
out, peak32, peak64, clock = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
def load(flavour):
    d = json.load(open(f"{out}/{flavour}.json"))
    r = {}
    for b in d["benchmarks"]:
        unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
        name = b["name"].split("/")
        key = name[0] + ("_2threads" if len(name) > 1 and name[1] == "2" else "")
        r[key] = dict(b, wall=b["real_time"] * unit, cpu=b["cpu_time"] * unit)
    return r
torch = {}
for line in open(f"{out}/torch.txt"):
    k, v = line.strip().split("=", 1)
    torch[k] = v
def torch_best(prec, what, c):
    suffix = {"inf": "_inference", "upd": "_update"}[what] + ("_cpu" if c == "cpu" else "")
    suffix += "_us" if what == "inf" else "_s"
    return min(float(v) for k, v in torch.items()
               if k.startswith(f"torch_{prec}_threads") and k.endswith(suffix))
ours = {f: load(f) for f in ("native", "portable")}
print(f"torch_version={torch['torch_version']}")
print(f"clock={clock} (headline ratios; 'cpu' = process CPU time, robust on a shared machine)")
for c in ("wall", "cpu"):
    for prec in ("fp32", "fp64"):
        print(f"pytorch_{prec}_inference_{c}_us={torch_best(prec, 'inf', c):.2f}")
        print(f"pytorch_{prec}_full_update_{c}_s={torch_best(prec, 'upd', c):.3f}")
for f, r in ours.items():
    for c in ("wall", "cpu"):
        print(f"exozero_{f}_policy_act_fp64_{c}_us={r['BM_PolicyInference'][c]*1e6:.2f}")
        print(f"exozero_{f}_actor_forward_fp32_{c}_us={r['BM_ActorForwardSingle<float>'][c]*1e6:.2f}")
        print(f"exozero_{f}_actor_forward_fp64_{c}_us={r['BM_ActorForwardSingle<double>'][c]*1e6:.2f}")
    for prec, T, peak in (("fp32", "float", peak32), ("fp64", "double", peak64)):
        b = r[f"BM_FullPpoUpdate<{T}>"]
        if f == "portable":
            peak = peak / 4  # SSE2: 4 fp32 / 2 fp64 lanes instead of 16 / 8 (AVX-512)
        flop = b["MFLOP_per_sample"] * 1e6 * 8192 * 10
        for c in ("wall", "cpu"):
            gflops = flop / b[c] * 1e-9
            print(f"exozero_{f}_{prec}_full_update_{c}_s={b[c]:.3f} samples_per_s={81920/b[c]:.0f} "
                  f"gflops={gflops:.1f} ({100*gflops/peak:.0f}% of {peak:.0f} peak per core; "
                  f"{b['MFLOP_per_sample']:.3f} MFLOP/sample of matrix products)")
            print(f"speedup_vs_pytorch_{f}_{prec}_{c}={torch_best(prec, 'upd', c)/b[c]:.2f}")
        b2 = r[f"BM_FullPpoUpdate<{T}>_2threads"]
        print(f"exozero_{f}_{prec}_full_update_2threads_wall_s={b2['wall']:.3f} "
              f"(optimizer_threads=2; vs PyTorch's best wall {torch_best(prec, 'upd', 'wall'):.3f} s)")
nat = ours["native"]
best_inf = min(torch_best("fp32", "inf", clock), torch_best("fp64", "inf", clock))
print(f"speedup_vs_pytorch_inference_fp32_actor={torch_best('fp32', 'inf', clock)/(nat['BM_ActorForwardSingle<float>'][clock]*1e6):.2f}")
print(f"speedup_vs_pytorch_inference={best_inf/(nat['BM_PolicyInference'][clock]*1e6):.2f}")
print(f"speedup_vs_pytorch={torch_best('fp32', 'upd', clock)/nat['BM_FullPpoUpdate<float>'][clock]:.2f}")
# The path `exozero train` takes after the README's build (issue 16 item 4): the default build is
# the native one (EXOZERO_NATIVE=ON) and PpoTrainer optimises in fp32 (PpoConfig::precision,
# `ppo.precision`), the same PpoOptimizer<float> this benchmark times; against PyTorch in fp32,
# its default. The portable fp64 path (EXOZERO_NATIVE=OFF, ppo.precision: fp64) beside it.
dft = ours["native"]
print(f"speedup_vs_pytorch_default={torch_best('fp32', 'upd', clock)/dft['BM_FullPpoUpdate<float>'][clock]:.2f}")
print(f"speedup_vs_pytorch_portable_fp64={torch_best('fp64', 'upd', clock)/ours['portable']['BM_FullPpoUpdate<double>'][clock]:.2f}")
PYEOF
