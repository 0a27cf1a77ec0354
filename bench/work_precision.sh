#!/usr/bin/env bash
# Work-precision of RK4 and DOPRI5 on the Table 6 case: writes docs/figures/work-precision.csv
# and docs/figures/work-precision.png (bench/work_precision.py). Not part of the test run.
#   bench/work_precision.sh [BUILD_DIR]        (default: build, configured as Release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
if ! dpkg-query -W -f='${Status}' python3-matplotlib 2>/dev/null | grep -q "install ok installed"; then
  echo "work_precision: installing python3-matplotlib (figure only; the tests do not need it)"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends python3-matplotlib >/dev/null
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target twip_peer -j"$(nproc)" >/dev/null
/usr/bin/python3 bench/work_precision.py "$build"
