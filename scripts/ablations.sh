#!/usr/bin/env bash
# Issue 16 item 5: does the gain adaptation itself help? Trains the two ablation variants of the
# shipped configuration and evaluates every variant on the same held-out subjects (8 sampled with
# seed 9000 + the 4 presets) and scenarios as the README's held-out evaluation, each paired against
# the best constant gains (the tuned itsmc: aitsmc with fixed gains is the itsmc, tuned with 200
# CMA-ES evaluations x 16 runs x 4 s = 12 800 s simulated, more than the training's
# 600 x 600 decisions x 10 ms = 3 600 s):
#   default       LSTM + attention, our reward        policies/aitsmc_default.policy (shipped)
#   memoryless    an MLP on the last frame            policies/ablation_memoryless.train.yaml
#   paper_reward  the eq. 37 Lyapunov cost alone      policies/ablation_paper_reward.train.yaml
# Every step resumes (train --resume, evaluate's jobs/), so an interrupted run goes on when run
# again. Prints one table; OUT/ablations.json holds the numbers.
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
for v in memoryless paper_reward; do  # --resume: from the checkpoint when there is one, else fresh
  "$EXOZERO" train "policies/ablation_$v.train.yaml" --out "$OUT/train_$v" --resume
done
evaluate() {  # NAME POLICY
  "$EXOZERO" evaluate --scenarios "$SCENARIOS" --subjects 8 --seed 9000 --controllers itsmc,aitsmc \
    --policy "$2" --threads "$THREADS" --out "$OUT/eval_$1" > /dev/null
}
evaluate default policies/aitsmc_default.policy
evaluate memoryless "$OUT/train_memoryless/best.policy"
evaluate paper_reward "$OUT/train_paper_reward/best.policy"
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
rows, res = [], {}
for v in ("default", "memoryless", "paper_reward"):
    s = json.load(open(f"{out}/eval_{v}/summary.json"))
    res[v] = {}
    for name, sc in s["scenarios"].items():
        p = sc["paired"]["itsmc"]
        def f(m):
            x = p[m]["finished"]
            return {"diff_mean": x["diff_mean"], "ci95": x["ci95"], "wilcoxon_p": x["wilcoxon_p"], "n": x["n"]}
        a = sc["controllers"]["aitsmc"]
        i = sc["controllers"]["itsmc"]
        res[v][name] = {"aitsmc_ISE": a["ISE"]["finished"]["mean"], "itsmc_ISE": i["ISE"]["finished"]["mean"],
                        "aitsmc_wins": p["ISE_outcome"]["aitsmc_wins"], "losses": p["ISE_outcome"]["aitsmc_losses"],
                        "ISE": f("ISE"), "cuff_rms": f("cuff_rms"), "chattering": f("chattering"), "CE": f("CE")}
        r = res[v][name]
        rows.append(f"{v:<13} {name:<22} {r['aitsmc_ISE']:.4g} vs {r['itsmc_ISE']:.4g} "
                    f"({100 * (r['aitsmc_ISE'] / r['itsmc_ISE'] - 1):+.1f} %, CI of the difference "
                    f"[{r['ISE']['ci95'][0]:+.3g}, {r['ISE']['ci95'][1]:+.3g}], p {r['ISE']['wilcoxon_p']:.2g}, "
                    f"lower on {r['aitsmc_wins']}/{r['aitsmc_wins'] + r['losses']})  cuff_rms diff "
                    f"{r['cuff_rms']['diff_mean']:+.3g} N  chattering diff {r['chattering']['diff_mean']:+.3g} N m/s")
tmp = f"{out}/ablations.json.tmp"
with open(tmp, "w") as fh:
    json.dump(res, fh, indent=2)
import os
os.replace(tmp, f"{out}/ablations.json")
print("variant       scenario               ISE aitsmc vs the best constant gains (tuned itsmc), paired over held-out subjects")
print("\n".join(rows))
PY
