#!/usr/bin/env bash
# The closed loop from the command line: columns and summary, the rerun from the written scenario,
# and bad closed-loop tables (exit 2, file:line: key in the message, nothing written).
source "$(dirname "$0")/cli_lib.sh"

"$twip" simulate "$src/examples/balance_pid.toml" -o "$tmp/run" --set simulation.duration=1 -q
check "closed-loop simulate exits 0" test $? -eq 0
header=$(head -1 "$tmp/run/timeseries.csv")
for col in 'gamma_ref\[rad\]' 'gamma_est\[rad\]' 'cmd1\[N\*m\]' 'applied2\[N\*m\]' 'gyro_y_meas\[rad/s\]' 'E_drawn\[J\]'; do
  check "csv has $col" grep -q ",$col" <<<"$header"
done
check "summary has the closed-loop block" grep -q '"closed_loop"' "$tmp/run/summary.json"
check "summary says it balanced" grep -q '"fell": false' "$tmp/run/summary.json"
"$twip" simulate "$tmp/run/scenario.toml" -o "$tmp/rerun" -q
check "rerun from the written scenario is bit-identical" cmp -s "$tmp/run/timeseries.csv" "$tmp/rerun/timeseries.csv"

"$twip" simulate "$src/examples/balance_pid_voltage.toml" -o "$tmp/volt" --set simulation.duration=0.5 -q
check "voltage csv has currents and volt commands" grep -q ',i1\[A\].*,cmd1\[V\]' <(head -1 "$tmp/volt/timeseries.csv")

"$twip" simulate "$src/examples/balance_lqr.toml" -o "$tmp/bad" --set 'controller.q=[1,1,-10,1,0.1,0.1]' 2>"$tmp/err"
check "negative LQR weight exits 2" test $? -eq 2
check "negative LQR weight names the key" grep -q 'controller.q: q\[2\]' "$tmp/err"
check "negative LQR weight writes nothing" test ! -e "$tmp/bad"
"$twip" simulate "$src/examples/balance_lqr.toml" -o "$tmp/bad" --set controller.rate=2 2>"$tmp/err"
check "rate below the bandwidth exits 2" test $? -eq 2
check "rate below the bandwidth says so" grep -q 'bandwidth' "$tmp/err"
printf '[robot]\npreset = "ghaffari2015"\n[simulation]\nduration = 1.0\noutput_step = 0.01\n[controller]\ntype = "pid"\nbalance_kp = -3\n' >"$tmp/bad.toml"
"$twip" simulate "$tmp/bad.toml" -o "$tmp/bad" 2>"$tmp/err"
check "negative PID gain exits 2" test $? -eq 2
check "negative PID gain names file, line and key" grep -q "bad.toml:8: controller.balance_kp" "$tmp/err"
check "nothing written" test ! -e "$tmp/bad"

finish
