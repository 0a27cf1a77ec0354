#!/usr/bin/env bash
# Peer comparison in one command: twip vs SciPy solve_ivp (same equations, same rtol) and vs
# MuJoCo (same robot, Euler at 1 ms), measured in the same run; prints a table and writes
# bench/results/peers.json. Not part of the test run.
#   bench/compare_peers.sh [BUILD_DIR]        (default: build, configured as Release)
# Needs (and installs with apt-get if missing): python3-numpy, python3-scipy, libmujoco-dev.
# Without MuJoCo (e.g. no apt access) the MuJoCo rows are skipped with a message.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
need=(python3-numpy python3-scipy libmujoco-dev)
missing=()
for p in "${need[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "compare_peers: installing ${missing[*]} (benchmark only; the tests do not need them)"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  if ! { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq \
         --no-install-recommends "${missing[@]}" >/dev/null; }; then
    echo "compare_peers: could not install ${missing[*]}; rows that need them are skipped" >&2
  fi
fi
dpkg-query -W -f='${Status}' python3-scipy 2>/dev/null | grep -q "install ok installed" ||
  { echo "compare_peers: python3-scipy is required" >&2; exit 2; }
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=(twip_peer)
grep -q '^TWIP_MUJOCO_LIBRARY:FILEPATH=.*NOTFOUND' "$build/CMakeCache.txt" || targets+=(twip_mujoco)
cmake --build "$build" --target "${targets[@]}" -j"$(nproc)" >/dev/null
[ -x "$build/bench/twip_mujoco" ] || echo "compare_peers: MuJoCo not found, its rows are skipped"
mkdir -p bench/results
/usr/bin/python3 bench/peers/compare_peers.py "$build" bench/results/peers.json
