#!/usr/bin/env bash
# Installs every Debian package twip needs to build and test, and the report front end's npm
# packages (src/report/web/node_modules, from the committed package-lock.json). Idempotent; quiet
# when everything is present.
set -euo pipefail
cd "$(dirname "$0")/.."
packages=(
  g++ cmake make ninja-build clang-format
  libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  pkg-config librsvg2-dev libcairo2-dev
  python3 python3-sympy python3-numpy python3-matplotlib
  python3-dev pybind11-dev python3-tomli-w python3-pandas
  python3-pytest python3-hypothesis python3-nbconvert python3-nbformat python3-ipykernel
  python3-pip python3-setuptools python3-wheel python3-venv
  libopenmpi-dev openmpi-bin
  nodejs chromium
)
# npm: Debian's package, unless an npm is already on the PATH (e.g. one that came with Node.js).
command -v npm >/dev/null 2>&1 || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

# The report front end: npm ci when node_modules is missing or older than the lock file.
web=src/report/web
stamp=$web/node_modules/.package-lock.json
if [ ! -f "$stamp" ] || [ $web/package-lock.json -nt "$stamp" ] ||
   [ ! -x $web/node_modules/.bin/esbuild ]; then
  echo "setup: npm ci in $web/"
  (cd $web && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  touch "$stamp"
fi
