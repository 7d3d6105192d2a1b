#!/usr/bin/env bash
# Installs what exozero needs, only what is missing, and says what. Idempotent. Runs as root, or
# through sudo when not root. Nothing is downloaded but Debian packages and the report page's npm
# packages (pinned in scenarios/reports/page/package-lock.json).
#
#   bash scripts/setup.sh           what the main job needs: the Debian packages to build and run
#                                   exozero, and the report page's npm packages (npm ci)
#   bash scripts/setup.sh --test    also what only the tests need: assimp-testmodels, chromium (the
#                                   browser test of report.html) and python3-torch
#   bash scripts/setup.sh --torch   also python3-torch (169 packages with its dependencies), for
#                                   examples/ppo_gain.py only
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libsimbody-dev libeigen3-dev libassimp-dev libsundials-dev
  libyaml-cpp-dev libyaml-dev libmuparser-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin gnuplot-nox
  pybind11-dev python3-dev python3-numpy
  liburdfdom-dev libtinyxml2-dev liborocos-kdl-dev
  libhdf5-dev zlib1g-dev python3-h5py
)
for arg in "$@"; do
  case "$arg" in
    --test) packages+=(assimp-testmodels chromium python3-torch) ;;
    --torch) packages+=(python3-torch) ;;
    *) echo "setup: unknown option '$arg' (expected --test or --torch)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# Node.js and npm build the report page. A machine may have them from elsewhere (NodeSource's
# nodejs bundles npm and conflicts with Debian's npm package): the commands are what counts.
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} Debian packages (and node, npm) already installed"
else
  if [ ${#sudo_cmd[@]} -gt 0 ] && ! command -v sudo >/dev/null; then
    echo "setup: not root and no sudo; install: ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The report page's JavaScript libraries (three.js, uPlot) and bundler (esbuild), exactly as
# locked, into scenarios/reports/page/node_modules. Skipped when that lock is already installed.
page=scenarios/reports/page
lock_sum=$(sha256sum "$page/package-lock.json" | cut -d' ' -f1)
if [ -f "$page/node_modules/.exozero-lock" ] && [ "$(cat "$page/node_modules/.exozero-lock")" = "$lock_sum" ]; then
  echo "setup: report page npm packages already installed ($page/node_modules)"
else
  echo "setup: installing the report page's npm packages (npm ci in $page)"
  (cd "$page" && npm ci --no-audit --no-fund --loglevel=error)
  echo "$lock_sum" > "$page/node_modules/.exozero-lock"
fi
echo "setup: done"
