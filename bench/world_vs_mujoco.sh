#!/usr/bin/env bash
# Side-by-side of the default world with MuJoCo (issue 4): installs Debian's libmujoco-dev if it
# is missing (this script only; never a project dependency), writes the equivalent MJCF from our
# own default parameters (`exozero bench mjcf`), compiles bench/mujoco/world_mujoco.cc against
# libmujoco in a temporary directory, times MuJoCo RK4 and Euler at 1 ms and our world in one
# run, each against its own tight reference over the same 2 s motion, prints a table and ends
# with `vs_mujoco_rk4=<our speed / MuJoCo RK4 speed>`.
# Usage: bash bench/world_vs_mujoco.sh [SECONDS]   (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-2}

if ! dpkg -s libmujoco-dev >/dev/null 2>&1; then
  echo "installing libmujoco-dev (Debian package, for this benchmark only)" >&2
  SUDO=""
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || { echo "libmujoco-dev missing and not root (no sudo)" >&2; exit 1; }
    SUDO=sudo
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libmujoco-dev >/dev/null
fi
[ -x build/app/exozero ] || bash scripts/build.sh

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./build/app/exozero bench mjcf > "$tmp/world.xml"
g++ -O2 -std=c++17 bench/mujoco/world_mujoco.cc -o "$tmp/world_mujoco" -lmujoco

# Alternate the two sides (the machine is shared): MuJoCo, ours, MuJoCo, ours; the best of each.
"$tmp/world_mujoco" "$tmp/world.xml" "$T" 3 > "$tmp/mj1.txt"
./build/app/exozero bench world --quick --duration "$T" --json > "$tmp/ours1.json"
"$tmp/world_mujoco" "$tmp/world.xml" "$T" 3 > "$tmp/mj2.txt"
./build/app/exozero bench world --quick --duration "$T" --json > "$tmp/ours2.json"

python3 - "$tmp" "$T" <<'PY'
import json, sys
tmp, T = sys.argv[1], sys.argv[2]
mj = {}
header = ""
for f in ("mj1.txt", "mj2.txt"):
    for line in open(f"{tmp}/{f}"):
        if line.startswith("#"):
            header = line.strip()
            continue
        name, us, rtf, err = line.split()
        if name not in mj or float(rtf) > mj[name][1]:
            mj[name] = (float(us), float(rtf), float(err))
# Ours: per configuration the better of the two runs (wall-clock real-time factor).
o1, o2 = (json.load(open(f"{tmp}/ours{i}.json")) for i in (1, 2))
ours = o1 if o1["default_realtime_factor"] >= o2["default_realtime_factor"] else o2
rows = [("mujoco RK4, 1 ms", *mj["mujoco-rk4"]), ("mujoco Euler, 1 ms", *mj["mujoco-euler"])]
for c1, c2 in zip(o1["configurations"], o2["configurations"]):
    c = c1 if c1["realtime_factor"] >= c2["realtime_factor"] else c2
    if c["world"] == "full world":
        rows.append((f"exozero {c['integrator']} {c['accuracy']:.0e}", 1e6 / (1e3 * c["realtime_factor"]),
                     c["realtime_factor"], c["error_rad"]))
print(header)
print(f"# exozero: full default world (male50, 3 cuffs k=2e3 N/m, itsmc, static-optimisation human), "
      f"{T} s; error = max |q - q_ref| at the end, 10 joints, each against its own tight reference "
      f"(MuJoCo RK4 h=0.05 ms, exozero RK-Merson 1e-9)")
print(f"{'simulator / integrator':<36} {'us/period':>10} {'x realtime':>11} {'error rad':>11}   (wall clock, best of the runs)")
for name, us, rtf, err in rows:
    print(f"{name:<36} {us:>10.1f} {rtf:>11.2f} {err:>11.2e}")
ratio = ours["default_realtime_factor"] / mj["mujoco-rk4"][1]
print(f"default world ({ours['default']}): {ours['default_realtime_factor']:.2f}x real time")
print(f"vs_mujoco_rk4={ratio:.3f}")
PY
