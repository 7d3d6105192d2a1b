#!/usr/bin/env bash
# Issue 16 items 2 and 5: does the gain adaptation itself help, and what makes it work? Trains
# four variants with the same budget (600 PPO updates, 360 000 decisions, seed 1) and evaluates
# each on the same held-out subjects (8 sampled with seed 9000 + the 4 presets) and scenarios as
# the README's held-out evaluation, paired against the best constant gains: the tuned itsmc
# (aitsmc with fixed gains is the itsmc; tuned with 200 CMA-ES evaluations x 16 runs x 4 s =
# 12 800 s simulated, more than a training's 600 x 600 decisions x 10 ms = 3 600 s).
#   paper_reward  LSTM + attention, the eq. 37 cost alone  policies/aitsmc_default.train.yaml (shipped)
#   our_reward    LSTM + attention, our reward             policies/ablation_our_reward.train.yaml
#   memoryless    an MLP on the last frame, our reward     policies/ablation_memoryless.train.yaml
#   per_joint     15 gains (K1..K3 per joint), our reward  policies/ablation_per_joint.train.yaml
# A training whose OUT/train_<variant>/policy.policy exists is done and is not run again; an
# interrupted one resumes from its checkpoint; evaluations resume from their jobs/. Prints one
# table; OUT/ablations.json holds the numbers.
#
#   bash scripts/ablations.sh                       # into runs/ablations/
#   OUT=runs/abl2 THREADS=2 bash scripts/ablations.sh
set -euo pipefail
cd "$(dirname "$0")/.."
EXOZERO=${EXOZERO:-build/app/exozero}
OUT=${OUT:-runs/ablations}
THREADS=${THREADS:-2}
SCENARIOS=${SCENARIOS:-scenarios/paper_scenario1.yaml,scenarios/paper_scenario2.yaml,scenarios/elbow_sinusoid_0p5hz.yaml,scenarios/elbow_sinusoid_1hz.yaml}
[ -x "$EXOZERO" ] || { echo "ablations.sh: $EXOZERO not found; build first (bash scripts/build.sh)" >&2; exit 1; }
mkdir -p "$OUT"
config() {
  case $1 in
    paper_reward) echo policies/aitsmc_default.train.yaml ;;
    *) echo "policies/ablation_$1.train.yaml" ;;
  esac
}
variants=(paper_reward our_reward memoryless per_joint)
for v in "${variants[@]}"; do
  [ -f "$OUT/train_$v/policy.policy" ] && continue
  "$EXOZERO" train "$(config "$v")" --out "$OUT/train_$v" --resume
done
for v in "${variants[@]}"; do
  "$EXOZERO" evaluate --scenarios "$SCENARIOS" --subjects 8 --seed 9000 --controllers itsmc,aitsmc \
    --policy "$OUT/train_$v/best.policy" --threads "$THREADS" --out "$OUT/eval_$v" > /dev/null
done
/usr/bin/python3 - "$OUT" "${variants[@]}" <<'PY'
import json, os, sys
out, variants = sys.argv[1], sys.argv[2:]
rows, res = [], {}
for v in variants:
    s = json.load(open(f"{out}/eval_{v}/summary.json"))
    best = json.load(open(f"{out}/train_{v}/best.json"))
    res[v] = {"validation_J": best["validation_J"], "validation_J_itsmc": best["validation_J_itsmc"],
              "best_update": best["update"], "scenarios": {}}
    rows.append(f"{v}: validation J {best['validation_J']:.5g} (itsmc {best['validation_J_itsmc']:.5g}, "
                f"best at update {best['update']})")
    for name, sc in s["scenarios"].items():
        p = sc["paired"]["itsmc"]
        def f(m):
            x = p[m]["finished"]
            return {"diff_mean": x["diff_mean"], "ci95": x["ci95"], "wilcoxon_p": x["wilcoxon_p"], "n": x["n"]}
        # Means over the subjects where both ran to the end (values of runs that did not are null).
        va, vi = sc["controllers"]["aitsmc"]["ISE"]["values"], sc["controllers"]["itsmc"]["ISE"]["values"]
        both = [(x, y) for x, y in zip(va, vi) if x is not None and y is not None]
        r = {"aitsmc_ISE": sum(x for x, _ in both) / len(both), "itsmc_ISE": sum(y for _, y in both) / len(both),
             "subjects": len(both), "aitsmc_wins": p["ISE_outcome"]["aitsmc_wins"],
             "aitsmc_losses": p["ISE_outcome"]["aitsmc_losses"],
             "ISE": f("ISE"), "cuff_rms": f("cuff_rms"), "chattering": f("chattering"), "CE": f("CE"),
             "itsmc_chattering": sc["controllers"]["itsmc"]["chattering"]["mean"]}
        res[v]["scenarios"][name] = r
        rows.append(f"  {name:<22} ISE {r['aitsmc_ISE']:.4g} vs {r['itsmc_ISE']:.4g} "
                    f"({100 * (r['aitsmc_ISE'] / r['itsmc_ISE'] - 1):+.1f} %, paired CI "
                    f"[{r['ISE']['ci95'][0]:+.3g}, {r['ISE']['ci95'][1]:+.3g}], p {r['ISE']['wilcoxon_p']:.2g}, "
                    f"lower on {r['aitsmc_wins']}/{r['aitsmc_wins'] + r['aitsmc_losses']}); cuff RMS "
                    f"{r['cuff_rms']['diff_mean']:+.3g} N; chattering {r['chattering']['diff_mean']:+.3g} N m/s "
                    f"(itsmc {r['itsmc_chattering']:.4g}); CE {r['CE']['diff_mean']:+.3g}")
tmp = f"{out}/ablations.json.tmp"
with open(tmp, "w") as fh:
    json.dump(res, fh, indent=2)
os.replace(tmp, f"{out}/ablations.json")
print("aitsmc variant vs the best constant gains (the tuned itsmc), paired over the held-out subjects:")
print("\n".join(rows))
PY
