#!/usr/bin/env bash
# twip report end to end: builds runs and reports with the built twip, checks bad input at the
# command line, then opens every report in headless Chromium (tests/report/browser_test.mjs).
# Usage: report_test.sh TWIP_BINARY SOURCE_DIR OUT_DIR
#   OUT_DIR keeps the runs, the reports and the screenshots (in the build folder).
source "$(dirname "$0")/cli_lib.sh"
out=$3
rm -rf "$out" && mkdir -p "$out"

# ---- Runs and reports.
"$twip" simulate "$src/examples/ghaffari2015_table6.toml" -o "$out/table6" --report -q
check "simulate --report exits 0" test $? -eq 0
check "simulate --report writes DIR/report.html" test -s "$out/table6/report.html"
"$twip" compare -o "$out/compare" --report -q
check "compare --report exits 0" test $? -eq 0
check "compare --report writes DIR/report.html" test -s "$out/compare/report.html"
"$twip" simulate "$src/examples/ghaffari2015_table6.toml" -o "$out/long" -q \
  --set simulation.output_step=0.001
"$twip" report "$out/long" -q
check "report of one run writes RUN_DIR/report.html" test -s "$out/long/report.html"
check "long run has 100001 rows" test "$(($(wc -l <"$out/long/timeseries.csv") - 1))" -eq 100001
"$twip" simulate "$src/examples/appendix_a_voltage_step.toml" -o "$out/voltage" --report -q
check "voltage run report" test -s "$out/voltage/report.html"

# Markup in the scenario text and the title must come out as text.
"$twip" simulate --set simulation.duration=1 --set 'scenario.description=</script><b>x</b>' \
  -o "$out/xss" -q
"$twip" report "$out/xss" -o "$out/xss/report.html" --title '</title><b>t</b>' -q
check "report with markup in the description" test -s "$out/xss/report.html"
check "no raw </script><b> in the page" test -z "$(grep -F '</script><b>' "$out/xss/report.html")"

# A run with columns an open-loop run does not write (closed-loop signals, a measured heading,
# an unknown foo): grouped by the name rule.
mkdir -p "$out/future"
cp "$out/xss/summary.json" "$out/xss/scenario.toml" "$out/future/"
awk -F, 'NR == 1 { print $0 ",gamma_est[rad],gamma_ref[rad],cmd1[N*m],x_dot_meas[m/s]," \
                           "theta_meas[rad],foo[1]"; next }
         { print $0 "," $5 * 0.9 ",0," $2 * 0.1 "," $13 "," $4 ",1" }' "$out/xss/timeseries.csv" \
  >"$out/future/timeseries.csv"
"$twip" report "$out/future" -q
check "report of a run with unknown columns" test -s "$out/future/report.html"

# Several runs given by hand: default file beside the first run folder.
"$twip" report "$out/compare/modified" "$out/compare/conventional" -o "$out/overlay.html" -q
check "report of two runs" test -s "$out/overlay.html"

# ---- Bad input: exit 2, the error names the file (and line), nothing written.
"$twip" report "$out/nosuch" -o "$out/bad1.html" 2>"$out/err"
check "missing run folder exits 2" test $? -eq 2
check "missing run folder is named" grep -q "nosuch: no such run folder" "$out/err"
check "missing run folder writes nothing" test ! -e "$out/bad1.html"
mkdir -p "$out/badcsv"
cp "$out/xss/summary.json" "$out/badcsv/"
head -4 "$out/xss/timeseries.csv" >"$out/badcsv/timeseries.csv"
echo "0.03,1,2,oops" >>"$out/badcsv/timeseries.csv"
"$twip" report "$out/badcsv" -o "$out/bad2.html" 2>"$out/err"
check "short CSV row exits 2" test $? -eq 2
check "short CSV row names file and line" \
  grep -q "badcsv/timeseries.csv:5: expected .* values" "$out/err"
check "short CSV row writes nothing" test ! -e "$out/bad2.html"
head -4 "$out/xss/timeseries.csv" >"$out/badcsv/timeseries.csv"
sed -n 5p "$out/xss/timeseries.csv" | sed 's/,[^,]*$/,abc/' >>"$out/badcsv/timeseries.csv"
"$twip" report "$out/badcsv" -o "$out/bad2.html" 2>"$out/err"
check "non-number exits 2" test $? -eq 2
check "non-number names file, line and column" \
  grep -q "timeseries.csv:5: column .*'abc' is not a number" "$out/err"
cp "$out/xss/timeseries.csv" "$out/badcsv/"
echo "{ not json" >"$out/badcsv/summary.json"
"$twip" report "$out/badcsv" -o "$out/bad2.html" 2>"$out/err"
check "bad summary.json exits 2" test $? -eq 2
check "bad summary.json is named" grep -q "badcsv/summary.json: invalid JSON" "$out/err"
rm "$out/badcsv/summary.json"
"$twip" report "$out/badcsv" -o "$out/bad2.html" 2>"$out/err"
check "missing summary.json exits 2" test $? -eq 2
check "missing summary.json is named" grep -q "badcsv/summary.json: cannot open" "$out/err"
check "bad input writes nothing" test ! -e "$out/bad2.html"
# A good report in place stays as it was when a later one fails; no temporary files are left.
cp "$out/table6/report.html" "$out/keep.html"
"$twip" report "$out/table6" "$out/badcsv" -o "$out/table6/report.html" 2>/dev/null
check "failed report leaves the existing file" cmp -s "$out/keep.html" "$out/table6/report.html"
check "no temporary files left" test -z "$(find "$out" -name '*.tmp-*')"
"$twip" report 2>/dev/null
check "report without a folder exits 2" test $? -eq 2

# ---- The pages in a browser.
node "$src/tests/report/browser_test.mjs" "$out" "$src"
check "browser checks pass" test $? -eq 0

finish
