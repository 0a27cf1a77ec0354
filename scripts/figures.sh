#!/usr/bin/env bash
# Static figures: redraws the README's docs/figures/table6.png (Debian's python3-matplotlib) and
# writes the figures of both reproductions into results/reproduce-*/figures/, each as SVG and PNG.
# twip writes both itself (`--figures DIR`: the SVG, and the PNG rendered with librsvg); so does
# `twip report RUN_DIR... --figures DIR` for the plots of a run report.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
if ! installed python3-matplotlib; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    python3-matplotlib >/dev/null
fi
scripts/build.sh >/dev/null
build/twip compare -o results/table6 -q
/usr/bin/python3 tools/plot_compare.py results/table6 docs/figures/table6.png
echo "wrote docs/figures/table6.png"
for paper in ghaffari2015 appendix-a; do
  build/twip reproduce "$paper" -o "results/reproduce-$paper" \
    --figures "results/reproduce-$paper/figures" -q
done
echo "wrote results/reproduce-*/figures/*.svg and *.png"
