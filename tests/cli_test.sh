#!/usr/bin/env bash
# End-to-end checks of the twip command line: outputs, exit codes, and that bad input writes
# nothing. Usage: cli_test.sh TWIP_BINARY SOURCE_DIR
source "$(dirname "$0")/cli_lib.sh"

# A good run writes the three files; the CSV header starts with the paper's symbols and units.
"$twip" simulate "$src/examples/ghaffari2015_table6.toml" -o "$tmp/run" --set simulation.duration=1 -q
check "simulate exits 0" test $? -eq 0
check "csv written" test -s "$tmp/run/timeseries.csv"
check "summary written" test -s "$tmp/run/summary.json"
check "scenario written" test -s "$tmp/run/scenario.toml"
header=$(head -1 "$tmp/run/timeseries.csv")
check "csv header" test "${header%%,phi1_dot*}" = "t[s],x[m],y[m],theta[rad],gamma[rad],u[m/s],theta_dot[rad/s],gamma_dot[rad/s],phi1[rad],phi2[rad]"
check "csv has energies" grep -q ',E_kin\[J\],E_pot\[J\],E_total\[J\],' <<<"$header"
rows=$(($(wc -l <"$tmp/run/timeseries.csv") - 1))
check "101 rows for 1 s at 10 ms" test "$rows" -eq 101
check "no temporary files left" test -z "$(find "$tmp/run" -name '*.tmp-*')"
check "summary has energies" grep -q '"max_relative_drift"' "$tmp/run/summary.json"

# The resolved scenario written with a run reproduces the run bit for bit.
"$twip" simulate "$tmp/run/scenario.toml" -o "$tmp/rerun" -q
check "rerun from written scenario is identical" cmp -s "$tmp/run/timeseries.csv" "$tmp/rerun/timeseries.csv"

# The built-in default is the Table 6 example.
"$twip" simulate -o "$tmp/default" --set simulation.duration=1 -q
check "default equals the example" cmp -s "$tmp/run/timeseries.csv" "$tmp/default/timeseries.csv"

# A voltage-driven run (appendix-A robot and motors): exit 0 (it ends on its pitch-limit event),
# the same leading columns, the motor columns after the mechanical ones, and a resolved scenario
# that reruns bit for bit. Torque runs have no motor columns.
"$twip" simulate "$src/examples/appendix_a_voltage_step.toml" -o "$tmp/volt" -q
check "voltage simulate exits 0" test $? -eq 0
vheader=$(head -1 "$tmp/volt/timeseries.csv")
check "voltage csv header" test "${vheader%%,phi1_dot*}" = "${header%%,phi1_dot*}"
check "voltage csv has the motor columns" grep -q ',gamma_wrapped\[rad\],V1\[V\],V2\[V\],i1\[A\],i2\[A\],omega_m1\[rad/s\],omega_m2\[rad/s\],P_el\[W\]$' <<<"$vheader"
check "torque csv has no motor columns" test "${header/V1\[V\]/}" = "$header"
check "summary has the motor summary" grep -q '"time_in_voltage_saturation"' "$tmp/volt/summary.json"
"$twip" simulate "$tmp/volt/scenario.toml" -o "$tmp/volt2" -q
check "voltage rerun from written scenario is identical" cmp -s "$tmp/volt/timeseries.csv" "$tmp/volt2/timeseries.csv"
"$twip" simulate "$src/examples/nxtway_gs.toml" -o "$tmp/nxt" -q
check "nxtway-gs example exits 0" test $? -eq 0
"$twip" simulate "$src/examples/step_torque.toml" --set input.quantity=voltage -o "$tmp/novolt" 2>"$tmp/err"
check "voltage without [motor] exits 2" test $? -eq 2
check "voltage without [motor] names the key" grep -q "input.quantity: input quantity 'voltage' needs a \[motor\]" "$tmp/err"
check "voltage without [motor] writes nothing" test ! -e "$tmp/novolt"

# compare writes both variants and the comparison.
"$twip" compare -o "$tmp/cmp" --set simulation.duration=2 -q
check "compare exits 0" test $? -eq 0
check "compare wrote both" test -s "$tmp/cmp/modified/timeseries.csv" -a -s "$tmp/cmp/conventional/timeseries.csv" -a -s "$tmp/cmp/comparison.json"

# presets
"$twip" presets | grep -q '^ghaffari2015$'
check "presets lists ghaffari2015" test $? -eq 0
"$twip" presets ghaffari2015 | grep -q '^I1w *= 0.009 '
check "preset prints Table 5's I1w" test $? -eq 0
"$twip" presets nosuch 2>"$tmp/err"
check "unknown preset exits 2" test $? -eq 2

# Bad input: one clear error naming file, line and key; exit 2; nothing written, and an
# existing output folder left as it was.
cp "$src/examples/ghaffari2015_table6.toml" "$tmp/bad.toml"
sed -i 's/^gamma = /gama = /' "$tmp/bad.toml"
line=$(grep -n '^gama = ' "$tmp/bad.toml" | cut -d: -f1)
"$twip" simulate "$tmp/bad.toml" -o "$tmp/badrun" 2>"$tmp/err"
check "unknown key exits 2" test $? -eq 2
check "error names file:line and key" grep -q "bad.toml:$line:.*gama" "$tmp/err"
check "nothing written on bad input" test ! -e "$tmp/badrun"
"$twip" simulate "$src/examples/ghaffari2015_table6.toml" -o "$tmp/run" --set robot.m_ch=-1 2>"$tmp/err"
check "negative mass exits 2" test $? -eq 2
check "negative mass error names the key" grep -q "m_ch" "$tmp/err"
"$twip" simulate "$src/examples/ghaffari2015_table6.toml" -o "$tmp/run2" --set robot.m_ch=-1 2>/dev/null
check "negative mass writes nothing" test ! -e "$tmp/run2"
"$twip" simulate "$tmp/rerun/scenario.toml" -o "$tmp/run" -q
check "existing output untouched by a failed run" cmp -s "$tmp/run/timeseries.csv" "$tmp/rerun/timeseries.csv"
# Work beyond the 1e8-step limit is refused before the run (it would never end), by its key.
"$twip" simulate "$src/examples/balance_lqr.toml" --set controller.rate=1e12 -o "$tmp/fast" \
  2>"$tmp/err"
check "a 1e12 Hz controller exits 2" test $? -eq 2
check "and names the rate and the ticks it needs" \
  grep -qF -- "--set controller.rate=1e12: controller.rate: gives 1e+13 controller ticks" "$tmp/err"
check "and writes nothing" test ! -e "$tmp/fast"
# A run that fails numerically says why on stderr, also with -q, and exits 1.
"$twip" simulate --set robot.m_ch=1e308 -o "$tmp/huge" -q 2>"$tmp/err"
check "a failed run exits 1" test $? -eq 1
check "with the reason on stderr under -q" grep -q "the run failed: non_finite" "$tmp/err"
"$twip" simulate --set robot.r_w=1e308 -o "$tmp/wide" -q 2>"$tmp/err"
check "overflowing signals fail the run (exit 1)" test $? -eq 1
check "naming the signal" grep -q "non_finite: the signal [A-Za-z0-9_]* is \(inf\|NaN\) at t = 0 s" "$tmp/err"
"$twip" simulate --set nosuchtable.key=1 -o "$tmp/run3" 2>"$tmp/err"
check "bad --set exits 2" test $? -eq 2
"$twip" simulate "$tmp/does-not-exist.toml" 2>"$tmp/err"
check "missing file exits 2" test $? -eq 2
"$twip" frobnicate 2>/dev/null
check "unknown subcommand exits non-zero" test $? -ne 0

finish
