#!/usr/bin/env bash
# twip sweep / twip roa / twip_mpi_sweep end to end: sweep-file errors (exit 2, nothing written),
# runs.csv byte-identical for 1 and 2 threads and for --runs subsets, a clean stop on SIGINT
# (exit 130, complete rows in order, summary marked interrupted), the MPI run against the
# threaded one, and the region of attraction.
# Usage: cli_sweep_test.sh TWIP SOURCE_DIR [TWIP_MPI_SWEEP]
mpi_sweep=${3:-}
source "$(dirname "$0")/cli_lib.sh"
src=$(cd "$src" && pwd)
py=/usr/bin/python3
sweep=$src/examples/sweep_robustness.toml

# ---- Errors in the sweep file -------------------------------------------------------------------
cat >"$tmp/bad.toml" <<EOF
[sweep]
scenario = "$src/examples/balance_lqr.toml"
mode = "monte_carlo"
runs = 10
[[sweep.parameter]]
key = "robot.m_chh"
distribution = "uniform"
low = 1
high = 2
EOF
"$twip" sweep "$tmp/bad.toml" -o "$tmp/bad_out" 2>"$tmp/err.txt"
check "bad sweep file: exit 2" test $? -eq 2
check "bad sweep file: file, line and key named" grep -q \
  "bad.toml:6: sweep.parameter\[1\].key: robot.m_chh: unknown key 'm_chh' in \[robot\]" \
  "$tmp/err.txt"
check "bad sweep file: nothing written" test ! -e "$tmp/bad_out"
sed -i 's/robot.m_chh/robot.m_ch/; s/^high = 2/high = 2\nstd = 3/' "$tmp/bad.toml"
"$twip" sweep "$tmp/bad.toml" -o "$tmp/bad_out" 2>"$tmp/err.txt"
check "key not of the distribution: exit 2" test $? -eq 2
check "key not of the distribution: named" grep -q \
  "bad.toml:10: sweep.parameter\[1\].std: 'std' does not apply to distribution \"uniform\"" \
  "$tmp/err.txt"
check "nothing written (2)" test ! -e "$tmp/bad_out"
"$twip" sweep "$tmp/missing.toml" -o "$tmp/bad_out" 2>"$tmp/err.txt"
check "missing sweep file: exit 2" test $? -eq 2
"$twip" sweep "$src/examples/sweep_grid.toml" --runs 1000 -o "$tmp/bad_out" 2>"$tmp/err.txt"
check "--runs beyond the grid: exit 2" test $? -eq 2
check "--runs beyond the grid: nothing written" test ! -e "$tmp/bad_out"

# ---- Invalid sampled values are error runs -------------------------------------------------------
cat >"$tmp/neg.toml" <<EOF
[sweep]
scenario = "$src/examples/balance_lqr.toml"
mode = "grid"
set = ["simulation.duration=0.2"]
[[sweep.parameter]]
key = "robot.m_ch"
values = [3.99, -1.0]
EOF
"$twip" sweep "$tmp/neg.toml" -o "$tmp/neg" -q
check "negative mass: the sweep succeeds" test $? -eq 0
check "negative mass: that run is an error with its message" \
  grep -q '^1,-1,error,.*robot.m_ch' "$tmp/neg/runs.csv"
check "negative mass: the other run is fine" grep -q '^0,3.99,ok,' "$tmp/neg/runs.csv"

# ---- Thread-count and subset invariance ----------------------------------------------------------
"$twip" sweep "$sweep" --runs 200 --threads 1 -o "$tmp/t1" -q
check "200 runs, 1 thread: exit 0" test $? -eq 0
"$twip" sweep "$sweep" --runs 200 --threads 2 -o "$tmp/t2" -q
check "200 runs, 2 threads: exit 0" test $? -eq 0
check "runs.csv identical for 1 and 2 threads" cmp "$tmp/t1/runs.csv" "$tmp/t2/runs.csv"
check "201 lines (header + 200 rows)" test "$(wc -l <"$tmp/t1/runs.csv")" -eq 201
check "no partial file left" test ! -e "$tmp/t1/runs.csv.partial"
check "sweep file copied" cmp "$sweep" "$tmp/t1/sweep.toml"
check "scenario copied" cmp "$src/examples/balance_lqr.toml" "$tmp/t1/scenario.toml"
# SIMD lanes (8 runs per batch) against every run on its own: the same bytes.
"$twip" sweep "$sweep" --runs 200 --no-lanes -o "$tmp/nolanes" -q
check "--no-lanes: exit 0" test $? -eq 0
check "runs.csv identical with and without SIMD lanes" \
  cmp "$tmp/t1/runs.csv" "$tmp/nolanes/runs.csv"
check "summary: all 200 runs in lanes, none with --no-lanes" \
  $py - "$tmp/t1/summary.json" "$tmp/nolanes/summary.json" <<'EOF'
import json, sys
a, b = (json.load(open(f))["lanes"] for f in sys.argv[1:3])
assert a["runs"] == 200 and a["width"] == 8 and a["isa"] in ("generic", "avx2", "avx512"), a
assert b["runs"] == 0 and b["isa"] == "off", b
EOF
# Every instruction set this CPU has gives the same bytes (TWIP_LANE_ISA chooses the kernels;
# one the CPU lacks falls back to the best it has).
for isa in generic avx2; do
  TWIP_LANE_ISA=$isa "$twip" sweep "$sweep" --runs 40 -o "$tmp/isa_$isa" -q
  check "TWIP_LANE_ISA=$isa: the first 40 rows as ever" \
    cmp "$tmp/isa_$isa/runs.csv" <(head -n 41 "$tmp/t1/runs.csv")
done
"$twip" sweep "$sweep" --runs 50 --threads 2 -o "$tmp/t50" -q
check "--runs 50 is the first 50 rows of --runs 200" \
  cmp "$tmp/t50/runs.csv" <(head -n 51 "$tmp/t1/runs.csv")
check "summary: counts, quantiles, not interrupted" $py - "$tmp/t1/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
r = s["runs"]
assert r["planned"] == 200 and r["finished"] == 200 and r["ok"] + r["fell"] + r["error"] == 200, r
assert not s["interrupted"]
assert abs(s["success_rate"] - r["ok"] / 200) < 1e-12
m = s["metrics"]["peak_pitch"]
assert m["q05"] <= m["q25"] <= m["q50"] <= m["q75"] <= m["q95"], m
assert s["runs_per_second"] > 0 and s["wall_time"] > 0
EOF
"$twip" sweep "$src/examples/sweep_grid.toml" --threads 2 -o "$tmp/grid" -q
check "grid example: 117 rows, payload slowest" $py - "$tmp/grid/runs.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 117, len(rows)
assert [int(r["index"]) for r in rows] == list(range(117))
assert rows[0]["disturbance.payload_mass"] == "0" and rows[12]["disturbance.payload_mass"] == "0"
assert rows[13]["disturbance.payload_mass"] == "0.5" and rows[12]["initial.gamma"] == "0.6"
EOF
# Its payload is there from t = 0, so its runs go in lanes too, with the same bytes.
"$twip" sweep "$src/examples/sweep_grid.toml" --no-lanes -o "$tmp/grid_nolanes" -q
check "grid example: runs.csv identical without lanes" \
  cmp "$tmp/grid/runs.csv" "$tmp/grid_nolanes/runs.csv"
check "grid example: every run in lanes" $py - "$tmp/grid/summary.json" <<'EOF'
import json, sys
assert json.load(open(sys.argv[1]))["lanes"]["runs"] == 117
EOF

# An example sweep in lanes and one by one (96 runs): the same bytes, every run in lanes, some
# runs falling.
check_lanes_example() {
  local name=$1
  "$twip" sweep "$src/examples/sweep_$name.toml" --runs 96 --threads 2 -o "$tmp/$name" -q
  check "$name example: exit 0" test $? -eq 0
  "$twip" sweep "$src/examples/sweep_$name.toml" --runs 96 --no-lanes \
    -o "$tmp/${name}_nolanes" -q
  check "$name example: runs.csv identical without lanes" \
    cmp "$tmp/$name/runs.csv" "$tmp/${name}_nolanes/runs.csv"
  check "$name example: every run in lanes, some fall" $py - "$tmp/$name/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["lanes"]["runs"] == 96, s["lanes"]
assert 0 < s["runs"]["fell"] < 96 and s["runs"]["error"] == 0, s["runs"]
EOF
}
check_lanes_example push    # pushes and slopes
check_lanes_example motors  # voltage-driven runs (DC motors with their currents as states)

# ---- SIGINT: a clean stop ------------------------------------------------------------------------
"$twip" sweep "$sweep" --runs 100000 --threads 2 -o "$tmp/int" -q &
pid=$!
for _ in $(seq 100); do  # until some rows are there (at most 10 s)
  [ -f "$tmp/int/runs.csv.partial" ] && [ "$(wc -l <"$tmp/int/runs.csv.partial")" -gt 250 ] && break
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"
check "SIGINT: exit 130" test $? -eq 130
check "SIGINT: runs.csv renamed from the partial file" \
  test -f "$tmp/int/runs.csv" -a ! -e "$tmp/int/runs.csv.partial"
check "SIGINT: complete rows in index order, equal to the uninterrupted run" \
  $py - "$tmp/int" "$tmp/t1/runs.csv" <<'EOF'
import csv, json, sys
d = sys.argv[1]
text = open(d + "/runs.csv").read()
assert text.endswith("\n")
rows = list(csv.reader(text.splitlines()))
header, body = rows[0], rows[1:]
assert all(len(r) == len(header) for r in body)
assert [int(r[0]) for r in body] == list(range(len(body)))
s = json.load(open(d + "/summary.json"))
assert s["interrupted"] is True, s["interrupted"]
assert s["runs"]["finished"] == len(body) and 0 < len(body) < 100000, (s["runs"], len(body))
ref = open(sys.argv[2]).read().splitlines()
n = min(len(ref), len(body) + 1)
assert text.splitlines()[:n] == ref[:n]
EOF

# ---- SIGTERM and SIGHUP (kill, timeout, a closed terminal): the same clean stop ------------------
for sig in TERM HUP; do
  "$twip" sweep "$sweep" --runs 100000 --threads 2 -o "$tmp/$sig" -q &
  pid=$!
  for _ in $(seq 100); do
    [ -f "$tmp/$sig/runs.csv.partial" ] && [ "$(wc -l <"$tmp/$sig/runs.csv.partial")" -gt 50 ] &&
      break
    sleep 0.1
  done
  kill -"$sig" "$pid"
  wait "$pid"
  code=$?
  check "SIG$sig: exit 128 + the signal" test "$code" -eq $((128 + $(kill -l "$sig")))
  check "SIG$sig: runs.csv whole, summary marked interrupted" $py - "$tmp/$sig" <<'EOF'
import csv, json, sys
d = sys.argv[1]
rows = list(csv.reader(open(d + "/runs.csv").read().splitlines()))
assert [int(r[0]) for r in rows[1:]] == list(range(len(rows) - 1))
assert json.load(open(d + "/summary.json"))["interrupted"] is True
EOF
done

# ---- MPI: the same bytes -------------------------------------------------------------------------
if [ -n "$mpi_sweep" ] && command -v mpirun >/dev/null; then
  root=()
  [ "$(id -u)" -eq 0 ] && root=(--allow-run-as-root)
  OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none \
    mpirun "${root[@]}" -np 2 --oversubscribe --mca btl self,vader \
    "$mpi_sweep" "$sweep" --runs 200 -o "$tmp/mpi" -q
  check "mpirun -np 2: exit 0" test $? -eq 0
  check "MPI runs.csv identical to twip sweep's" cmp "$tmp/mpi/runs.csv" "$tmp/t1/runs.csv"
  check "MPI summary: 2 ranks" grep -q '"workers": 2' "$tmp/mpi/summary.json"
  OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none \
    mpirun "${root[@]}" -np 2 --oversubscribe --mca btl self,vader \
    "$mpi_sweep" "$tmp/missing.toml" -o "$tmp/mpi_bad" 2>"$tmp/err.txt"
  check "MPI bad sweep file: exit 2, nothing written" test $? -eq 2 -a ! -e "$tmp/mpi_bad"
else
  echo "twip_mpi_sweep not built: MPI checks skipped"
fi

# ---- Region of attraction ------------------------------------------------------------------------
"$twip" roa "$src/examples/balance_lqr.toml" \
  --set simulation.duration=2 --set simulation.output_step=0.01 \
  --n 7 --gamma-max 0.8 --rate-max 3 --threads 2 -o "$tmp/roa" -q
check "roa: exit 0" test $? -eq 0
check "roa: map and summary" $py - "$tmp/roa" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/roa.csv")))
assert len(rows) == 49 and set(rows[0]) == {"gamma[rad]", "gamma_dot[rad/s]", "recovered"}
cell = {(float(r["gamma[rad]"]), float(r["gamma_dot[rad/s]"])): r["recovered"] for r in rows}
assert cell[(0.0, 0.0)] == "1" and cell[(0.8, 3.0)] == "0" and cell[(-0.8, -3.0)] == "0"
s = json.load(open(sys.argv[1] + "/roa.json"))
e = s["largest_recoverable_pitch_at_zero_rate"]["positive"]
assert 0.3 < e["recovered"] < e["failed"] <= e["recovered"] + 1.001e-3 < 0.8, e
EOF
check "roa: report.html with the map and the edges" $py - "$tmp/roa" <<'EOF'
import json, re, sys
html = open(sys.argv[1] + "/report.html", encoding="utf-8").read()
page_data = r'<script type="application/json" id="twip-data">(.*?)</script>'
data = json.loads(re.search(page_data, html, re.S).group(1))
rep = data["reproduction"]
fig = rep["experiments"][0]["blocks"][0]["figures"][0]
assert fig["id"] == "roa-map", fig["id"]
s = json.load(open(sys.argv[1] + "/roa.json"))
edge = s["largest_recoverable_pitch_at_zero_rate"]["positive"]["recovered"]
tables = rep["experiments"][0]["blocks"][0]["tables"]
rows = [t for t in tables if t["title"].startswith("Largest")][0]["rows"]
assert abs(float(rows[0][1]) - edge) < 1e-3, (rows, edge)
EOF
"$twip" roa "$src/examples/balance_lqr.toml" \
  --set simulation.duration=2 --set simulation.output_step=0.01 \
  --n 5 --gamma-max 0.8 --rate-max 3 --uncertainty robot.m_ch=0.4 --uncertainty robot.h=0.03 \
  --samples 4 -o "$tmp/roa_u" -q
check "roa with uncertainty: exit 0" test $? -eq 0
check "roa with uncertainty: fractions" $py - "$tmp/roa_u" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/roa.csv")))
assert len(rows) == 25 and "fraction" in rows[0]
assert all(0 <= float(r["fraction"]) <= 1 for r in rows)
s = json.load(open(sys.argv[1] + "/roa.json"))
assert s["uncertainty"]["samples"] == 4 and len(s["uncertainty"]["parameters"]) == 2
EOF
"$twip" roa "$src/examples/balance_lqr.toml" --uncertainty robot.nope=0.1 -o "$tmp/roa_bad" \
  2>"$tmp/err.txt"
check "roa bad uncertainty key: exit 2, nothing written" test $? -eq 2 -a ! -e "$tmp/roa_bad"
if $py -c "import matplotlib" 2>/dev/null; then
  $py "$src/tools/plot_roa.py" "$tmp/roa_u" >/dev/null
  check "plot_roa.py writes roa.png" test -s "$tmp/roa_u/roa.png"
fi
# Counts: a clear message, not CLI11's range up to the largest double.
"$twip" sweep "$sweep" --runs 0 -o "$tmp/zero" 2>"$tmp/err"
check "--runs 0 exits 2" test $? -eq 2
check "--runs 0 says what a count is" grep -q "^--runs: expected a whole number >= 1, got '0'" \
  "$tmp/err"
"$twip" sweep "$sweep" --threads many -o "$tmp/many" 2>"$tmp/err"
check "--threads many says so" grep -q "^--threads: expected a whole number >= 0, got 'many'" \
  "$tmp/err"

finish
