#!/usr/bin/python3
"""What a self-aligning forearm cuff buys: the anatomical exo's shoulder and elbow, rigid
(exos/anatomical.urdf, pronation joint actuated) against self-aligning
(exos/anatomical_self_aligning.urdf, a passive slide and roll under the forearm cuff), over a
grid of exo-base misalignments and two subjects, with one controller (itsmc). Runs the
scenario scenarios/urdf_self_aligning.yaml with overrides and prints a Markdown table.

  /usr/bin/python3 scripts/passive_joint_study.py [--exozero build/app/exozero] [--out DIR]
"""
import argparse
import json
import os
import subprocess
import sys

OFFSETS = [(0.0, 0.0, 0.0), (0.01, 0.0, 0.0), (0.02, 0.0, 0.0), (0.0, 0.015, 0.0), (0.02, 0.015, 0.0),
           (0.0, 0.0, 0.015)]
SUBJECTS = ["male50", "female50"]


def run(exozero, out, subject, offset, exo):
    xyz = "[{}, {}, {}]".format(*offset)
    sets = ["--set", f"subject={subject}", "--set", "controllers=[itsmc]"]
    if exo == "rigid":
        sets += ["--set", "exo={urdf: ../exos/anatomical.urdf, base: {xyz: %s}}" % xyz,
                 "--set", "cuffs.upper_arm.exo_link=upper_arm", "--set", "cuffs.forearm.exo_link=forearm"]
    else:
        sets += ["--set", f"exo.base.xyz={xyz}"]
    d = os.path.join(out, f"{exo}_{subject}_{offset[0]}_{offset[1]}_{offset[2]}")
    cmd = [exozero, "compare", "scenarios/urdf_self_aligning.yaml", "--controllers", "itsmc", "--no-plots",
           "--out", d] + sets
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)["controllers"]["itsmc"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exozero", default="build/app/exozero")
    ap.add_argument("--out", default="runs/passive_joint_study")
    a = ap.parse_args()
    rows = []
    for subject in SUBJECTS:
        for offset in OFFSETS:
            cells = {}
            for exo in ("rigid", "self_aligning"):
                c = run(a.exozero, a.out, subject, offset, exo)
                if c["status"] != "ok":
                    sys.exit(f"{exo} {subject} {offset}: {c['status']} {c['status_message']}")
                fa, ua = c["cuffs"]["forearm"], c["cuffs"]["upper_arm"]
                cells[exo] = (fa["rms"], fa["peak"], ua["rms"], c["null_space_force"]["rms"],
                              fa["pressure"]["peak"], fa["shear"]["peak"])
            rows.append((subject, offset, cells))
    print("| subject | exo base offset [cm] | forearm cuff RMS [N] | forearm peak [N] | upper-arm RMS [N] "
          "| null-space RMS [N] | forearm pressure peak [kPa] | forearm shear peak [kPa] |")
    print("|---|---|---|---|---|---|---|---|")
    for subject, offset, cells in rows:
        r, s = cells["rigid"], cells["self_aligning"]
        o = ", ".join(f"{100 * x:g}" for x in offset)
        print(f"| {subject} | {o} | " + " | ".join(f"{x:.2f} / {y:.2f}" for x, y in zip(r, s)) + " |")
    print("\nEach cell: rigid / self-aligning (itsmc, 8 s, scenarios/urdf_self_aligning.yaml).")


if __name__ == "__main__":
    main()
