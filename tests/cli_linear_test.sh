#!/usr/bin/env bash
# End-to-end checks of the linear-analysis commands: linearize, tf, bode, step.
# Usage: cli_linear_test.sh TWIP_BINARY SOURCE_DIR
source "$(dirname "$0")/cli_lib.sh"

# The appendix's (A45)-(A47) for V_r, printed the way the appendix prints them (4 digits; the
# second denominator coefficient is R/L = 474.0 where the appendix prints 473.8 and 474.2).
"$twip" tf --preset appendix-a --inputs V2 >"$tmp/tf.txt"
check "tf exits 0" test $? -eq 0
check "G11 (A45)" grep -qF '(2.963e+04 s^2 - 3.003e+05) / (s^5 + 474 s^4 + 4402 s^3 - 5994 s^2 - 3.423e+04 s)' "$tmp/tf.txt"
check "G21 (A46)" grep -qF -- '-9106 s / (s^4 + 474 s^3 + 4402 s^2 - 5994 s - 3.423e+04)' "$tmp/tf.txt"
check "G31 (A47)" grep -qF '2.117e+04 / (s^3 + 474 s^2 + 2955 s)' "$tmp/tf.txt"
"$twip" tf --preset appendix-a --json >"$tmp/tf.json"
check "tf --json is JSON with 6 channels" /usr/bin/python3 -c "import json,sys; d=json.load(open('$tmp/tf.json')); sys.exit(0 if len(d)==6 else 1)"
"$twip" tf --preset nxtway-gs >/dev/null
check "nxtway-gs tf" test $? -eq 0
"$twip" tf --preset ghaffari2015 --outputs gamma >"$tmp/tf2.txt"
check "torque-driven tf when there is no motor" grep -q '^tau1 -> gamma' "$tmp/tf2.txt"

# A scenario's [motor] table and its overrides drive the linear model: L = 0 removes the currents.
"$twip" tf "$src/examples/appendix_a_voltage_step.toml" --set motor.L=0 --inputs V2 --outputs gamma >"$tmp/tf3.txt"
check "scenario motor overrides reach the linear model" grep -q '^V2 -> gamma (order 3 of 9)' "$tmp/tf3.txt"

"$twip" linearize --preset ghaffari2015 >"$tmp/lin.txt"
check "linearize exits 0" test $? -eq 0
check "linearize prints A 9x9" grep -q '^A (9 x 9)' "$tmp/lin.txt"
"$twip" linearize --preset appendix-a --at u=0.5 >"$tmp/lin2.txt"
check "linearize at a steady speed, 11 states" grep -q '^A (11 x 11)' "$tmp/lin2.txt"
"$twip" linearize --preset ghaffari2015 --at u=1,theta_dot=0.5 --json >"$tmp/lin.json"
check "linearize at a steady turn, JSON" /usr/bin/python3 -c "import json; d=json.load(open('$tmp/lin.json')); assert len(d['A'])==9"

"$twip" bode --preset appendix-a --points 50 -o "$tmp/bode.csv"
check "bode exits 0" test $? -eq 0
check "bode header" grep -q '^omega\[rad/s\],V1->wheel_angle |G|\[dB\]' "$tmp/bode.csv"
check "bode rows" test "$(($(wc -l <"$tmp/bode.csv") - 1))" -eq 50
"$twip" step --preset appendix-a --t-end 0.5 --dt 0.01 --outputs gamma -o "$tmp/step.csv"
check "step rows" test "$(($(wc -l <"$tmp/step.csv") - 1))" -eq 51
# The yaw channel 21170/(s (s^2 + 474 s + 2955)) integrates: its impulse response tends to the
# DC gain of 21170/(s^2 + 474 s + 2955), 21170/2955 = 7.164 rad per V s.
"$twip" step --preset appendix-a --impulse --inputs V2 --outputs theta --t-end 3 --dt 0.001 -o "$tmp/imp.csv"
check "impulse response settles at 21170/2955" /usr/bin/python3 -c "
v = float(open('$tmp/imp.csv').read().split()[-1].split(',')[1]); import sys; sys.exit(0 if abs(v - 21170/2955) < 1e-3 * 7.164 else 1)"

# Bad input: clear error, exit 2.
"$twip" tf --preset nosuch 2>"$tmp/err"
check "unknown preset exits 2" test $? -eq 2
check "unknown preset lists presets" grep -q "available: ghaffari2015" "$tmp/err"
"$twip" tf --preset appendix-a --at u=abc 2>"$tmp/err"
check "bad operating point exits 2" test $? -eq 2
"$twip" linearize "$src/examples/ghaffari2015_table6.toml" --at initial 2>"$tmp/err"
check "not an equilibrium exits 2" test $? -eq 2
check "not an equilibrium is said" grep -qi "equilibri\|residual\|not" "$tmp/err"
"$twip" tf --preset ghaffari2015 --input voltage 2>"$tmp/err"
check "voltage without motor exits 2" test $? -eq 2
"$twip" tf --preset appendix-a --outputs nosuch 2>"$tmp/err"
check "unknown output exits 2" test $? -eq 2
"$twip" tf --preset appendix-a --outputs , >"$tmp/out" 2>"$tmp/err"
check "an empty --outputs list exits 2 (printed nothing, exit 0)" test $? -eq 2
check "and says the list is empty" grep -q "^twip: error: --outputs: no name given" "$tmp/err"

finish
