#!/usr/bin/env bash
# twip reproduce end to end: both reproductions from the built twip (from another working
# directory: the binary embeds what it runs), the measured values of ghaffari2015 against
# independent expectations, bad input, then both reports and every SVG in headless Chromium
# (tests/reproduce/browser_test.mjs).
# Usage: reproduce_test.sh TWIP_BINARY SOURCE_DIR OUT_DIR
source "$(dirname "$0")/cli_lib.sh"
out=$(realpath -m "$3")
twip=$(realpath "$twip")
src=$(realpath "$src")
rm -rf "$out" && mkdir -p "$out"
cd "$tmp"  # any directory: nothing is read from the source tree at run time

"$twip" reproduce ghaffari2015 -o "$out/ghaffari2015" --figures "$out/ghaffari2015/figures" \
  >"$out/ghaffari2015.txt"
check "reproduce ghaffari2015 exits 0" test $? -eq 0
for f in report.html reproduction.json table6/modified/timeseries.csv \
         table6/conventional/summary.json table6/modified-eq14/summary.json table6/comparison.json \
         smc/mm-based/summary.json smc/cm-based/scenario.toml; do
  check "ghaffari2015 writes $f" test -s "$out/ghaffari2015/$f"
done
check "ghaffari2015 prints the verdict counts" \
  grep -q "^verdicts: [0-9]* reproduced" "$out/ghaffari2015.txt"
check "ghaffari2015 prints the CM circle" \
  grep -q "the CM moves on a circle: circle fit radius 5.315 m" "$out/ghaffari2015.txt"
check "ghaffari2015 writes SVG figures" \
  test "$(ls "$out/ghaffari2015/figures" | grep -c '\.svg$')" -eq 14
check "ghaffari2015 writes PNG figures" \
  test "$(ls "$out/ghaffari2015/figures" | grep -c '\.png$')" -eq 14
check "ghaffari2015 counts each figure once" \
  grep -q "^14 figures (SVG and PNG) written to " "$out/ghaffari2015.txt"

"$twip" reproduce appendix-a -o "$out/appendix-a" --figures "$out/appendix-a/figures" \
  >"$out/appendix-a.txt"
check "reproduce appendix-a exits 0" test $? -eq 0
for f in report.html reproduction.json tf.json bode.csv step.csv; do
  check "appendix-a writes $f" test -s "$out/appendix-a/$f"
done
check "appendix-a prints the printed and twip's (A46)" \
  grep -q "printed: -9106 s / (s^4 + 473.8 s^3 + 4402 s^2 - 5994 s - 3.423e+04)" \
  "$out/appendix-a.txt"
check "appendix-a prints 473.8 as differing" \
  grep -q "\[differs\] denominator s⁴: printed 473.8, twip 473.99998" "$out/appendix-a.txt"
check "appendix-a: tf.json equals twip tf --json" \
  cmp -s "$out/appendix-a/tf.json" <("$twip" tf --preset appendix-a --inputs V2 --json)
check "appendix-a: bode.csv equals twip bode" \
  cmp -s "$out/appendix-a/bode.csv" <("$twip" bode --preset appendix-a --inputs V2)
check "appendix-a: step.csv equals twip step" \
  cmp -s "$out/appendix-a/step.csv" <("$twip" step --preset appendix-a --inputs V2)

# The default folder is results/reproduce-NAME (relative to the working directory).
"$twip" reproduce appendix-a -q
check "default output folder" test -s "$tmp/results/reproduce-appendix-a/report.html"

# The measured values against independent expectations (docs/model.md §6-7; both closed loops
# balance).
/usr/bin/python3 - "$out/ghaffari2015/reproduction.json" "$out/ghaffari2015" <<'PY'
import csv, json, math, sys
m = json.load(open(sys.argv[1]))["measured"]
fails = []
def near(name, value, want, tol):
    if not abs(value - want) <= tol:
        fails.append(f"{name} = {value}, expected {want} +- {tol}")
ol = m["open_loop"]
near("CM circle radius", ol["conventional"]["circle"]["radius"], 5.31, 0.01)
near("CM circle max residual", ol["conventional"]["circle"]["max_residual"], 0.025, 0.005)
near("MM energy drift (< 1e-8)", ol["modified"]["max_relative_energy_drift"], 0, 1e-8)
near("CM energy drift", ol["conventional"]["max_relative_energy_drift"], 6.3e-3, 0.2e-3)
e = m["energies"]
near("Table 5 kinetic", e["table5"]["kinetic"], 50.63, 0.01)
near("Table 5 potential", e["table5"]["potential"], 7.83, 0.01)
near("Table 5 total", e["table5"]["total"], 58.46, 0.01)
near("eq14 kinetic", e["eq14"]["kinetic"], 57.55, 0.01)
# Independently of twip's energy code: E_pot = m_ch g h (1 + cos(pi/2)) with Table 5's values.
p = json.load(open(sys.argv[2] + "/table6/modified/summary.json"))["parameters"]
val = lambda k: p[k]["value"] if isinstance(p[k], dict) else p[k]
near("E_pot = m_ch g h", e["table5"]["potential"], val("m_ch") * val("g") * val("h"), 1e-9)
cl = m["closed_loop"]
for k in ("mm_based", "cm_based"):
    if cl[k]["fell"] is not False:
        fails.append(f"closed loop {k}: fell = {cl[k]['fell']}, expected false")
    r = cl[k]["final_circle"]["radius"]
    # The final circle's radius is u / theta_dot at the end (steady turn).
    near(f"{k} final circle radius = u/theta_dot", r,
         cl[k]["final_u"] / cl[k]["final_theta_dot"], 1e-3 * r)
    near(f"{k} final pitch", cl[k]["final_pitch"], 0, 0.01)
# The final circle of the MM-based run, refitted here from the CSV's last 10 s (algebraic fit).
rows = list(csv.reader(open(sys.argv[2] + "/smc/mm-based/timeseries.csv")))
t_end = float(rows[-1][0])
pts = [(float(r[1]), float(r[2])) for r in rows[1:] if float(r[0]) >= t_end - 10 - 1e-9]
n = len(pts); mx = sum(x for x, _ in pts) / n; my = sum(y for _, y in pts) / n
suu = sum((x - mx) ** 2 for x, _ in pts); svv = sum((y - my) ** 2 for _, y in pts)
suv = sum((x - mx) * (y - my) for x, y in pts)
suuu = sum((x - mx) ** 3 for x, _ in pts); svvv = sum((y - my) ** 3 for _, y in pts)
suvv = sum((x - mx) * (y - my) ** 2 for x, y in pts)
svuu = sum((y - my) * (x - mx) ** 2 for x, y in pts)
det = suu * svv - suv * suv
uc = (0.5 * (suuu + suvv) * svv - 0.5 * (svvv + svuu) * suv) / det
vc = (0.5 * (svvv + svuu) * suu - 0.5 * (suuu + suvv) * suv) / det
R = math.sqrt(uc * uc + vc * vc + (suu + svv) / n)
fc = cl["mm_based"]["final_circle"]
near("MM-based final circle radius (refit)", fc["radius"], R, 1e-4)
near("MM-based final circle centre x (refit)", fc["centre_x"], uc + mx, 1e-4)
near("MM-based final circle centre y (refit)", fc["centre_y"], vc + my, 1e-4)
near("centre distance", cl["centre_distance"],
     math.hypot(fc["centre_x"] - cl["cm_based"]["final_circle"]["centre_x"],
                fc["centre_y"] - cl["cm_based"]["final_circle"]["centre_y"]), 1e-12)
for f in fails:
    print("FAILED:", f)
sys.exit(1 if fails else 0)
PY
check "ghaffari2015 measured values match the expectations" test $? -eq 0

# ---- Bad input: exit 2, nothing written.
"$twip" reproduce nosuchpaper -o "$out/bad" 2>"$out/err"
check "unknown paper exits 2" test $? -eq 2
check "unknown paper names the choices" grep -q "ghaffari2015" "$out/err"
check "unknown paper writes nothing" test ! -e "$out/bad"

# ---- twip report --figures: one SVG and one PNG per plot of the page.
"$twip" report "$out/ghaffari2015/table6/modified" "$out/ghaffari2015/table6/conventional" \
  -o "$out/t6.html" --figures "$out/t6-figures" -q
check "report --figures exits 0" test $? -eq 0
check "report --figures writes the path" test -s "$out/t6-figures/path.svg"
check "report --figures writes the energy" test -s "$out/t6-figures/energy-total.svg"
check "report --figures writes a group per unit" test -s "$out/t6-figures/group-pitch-rad_s.svg"
check "report --figures writes the PNG beside the SVG" test -s "$out/t6-figures/path.png"
"$twip" report "$out/ghaffari2015/smc/mm-based" -o "$out/smc.html" --figures "$out/smc-figures" \
  >"$out/smc-report.txt"
n_svg=$(ls "$out/smc-figures" | grep -c '\.svg$')
check "report --figures counts each figure once" test "$(tail -1 "$out/smc-report.txt")" \
  = "$n_svg figures (SVG and PNG) written to $out/smc-figures/"
check "report --figures: no closed-loop column in other signals" \
  test ! -e "$out/smc-figures/group-other.svg"

# ---- The pages and the SVGs in a browser.
node "$src/tests/reproduce/browser_test.mjs" "$out" "$src"
check "browser checks pass" test $? -eq 0

finish
