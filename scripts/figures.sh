#!/usr/bin/env bash
# Static figures.
#   scripts/figures.sh             redraws the README's docs/figures/table6.png (Debian's
#                                  python3-matplotlib) and writes the SVG and PNG figures of both
#                                  reproductions into results/reproduce-*/figures/
#   scripts/figures.sh --png DIR   converts every SVG in DIR (e.g. from `twip report ... --figures DIR`)
#                                  to PNG beside it
# twip writes SVG itself (`--figures DIR`, no browser). PNG needs a rasteriser: this script uses
# Debian's headless Chromium through playwright-core (tools/svg_to_png.mjs), so the twip binary
# never needs a browser.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
if [ "${1:-}" = "--png" ]; then
  shift
  for dir in "$@"; do node tools/svg_to_png.mjs "$dir"; done
  exit 0
fi
dpkg-query -W -f='${Status}' python3-matplotlib 2>/dev/null | grep -q "install ok installed" ||
  { SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"; DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends python3-matplotlib >/dev/null; }
scripts/build.sh >/dev/null
build/twip compare -o results/table6 -q
/usr/bin/python3 tools/plot_compare.py results/table6 docs/figures/table6.png
echo "wrote docs/figures/table6.png"
for paper in ghaffari2015 appendix-a; do
  build/twip reproduce "$paper" -o "results/reproduce-$paper" --figures "results/reproduce-$paper/figures" -q
  node tools/svg_to_png.mjs "results/reproduce-$paper/figures"
done
