#!/usr/bin/python3
"""How much compliant tendons move the straps' metrics: two summary.json files of the same
`exozero compare` run, rigid (OLD) and compliant (NEW) tendons (bench/human_model/tendon_metrics.sh).

    bench/human_model/tendon_metrics.py RIGID/summary.json COMPLIANT/summary.json

Prints, per controller, ISE and each cuff's RMS and peak force, rigid | compliant | relative
change, and the largest relative change of the ISE and the cuff RMS over every controller.
"""
import json
import sys


def main(old_path, new_path):
    old = json.load(open(old_path))["controllers"]
    new = json.load(open(new_path))["controllers"]
    worst = {"ISE": 0.0, "rms": 0.0, "peak": 0.0}
    print("| controller | metric | rigid | compliant | change |")
    print("|---|---|---:|---:|---:|")
    for name, a in old.items():
        b = new[name]
        rows = [("ISE", "ISE", a["ISE"], b["ISE"])]
        for cuff in a.get("cuffs", {}):
            for m in ("rms", "peak"):
                rows.append((f"{cuff} {m} [N]", m, a["cuffs"][cuff][m], b["cuffs"][cuff][m]))
        for label, kind, x, y in rows:
            rel = (y - x) / abs(x) if x else 0.0
            worst[kind] = max(worst[kind], abs(rel))
            print(f"| {name} | {label} | {x:.4g} | {y:.4g} | {100 * rel:+.2f} % |")
    print(f"largest |change|: ISE {100 * worst['ISE']:.2f} %, cuff RMS {100 * worst['rms']:.2f} %, "
          f"cuff peak {100 * worst['peak']:.2f} %")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
