#!/usr/bin/env bash
# The library as a user gets it: `cmake --install` into a prefix, then examples/cpp built against
# it with find_package(twip) in a project of its own, and run. The Table 6 example from the specs
# alone must give the CLI's numbers for the same case to the last digit printed.
#   install_test.sh TWIP SOURCE_DIR BUILD_DIR OUT_DIR
source "$2/tests/cli_lib.sh"
build=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
cmake --install "$build" --prefix "$out/prefix" >"$out/install.log" 2>&1
check "cmake --install succeeds" test $? -eq 0
check "the package config is installed" test -f "$out/prefix/lib/cmake/twip/twipConfig.cmake"
check "no report or application is installed" test ! -e "$out/prefix/include/twip/report"
gen=(); command -v ninja >/dev/null && gen=(-G Ninja)
cmake -S "$src/examples/cpp" -B "$out/quickstart" "${gen[@]}" -DCMAKE_PREFIX_PATH="$out/prefix" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$out/configure.log" 2>&1
check "a separate project finds the package" test $? -eq 0
cmake --build "$out/quickstart" >"$out/build.log" 2>&1
check "the quick-start examples build against it" test $? -eq 0
"$out/quickstart/table6" >"$out/table6.txt"
check "table6 runs" test $? -eq 0
"$twip" simulate --set simulation.duration=10 -o "$out/cli_table6" -q
expected=$(tail -n 1 "$out/cli_table6/timeseries.csv" |
  awk -F, '{printf "completed at t = 10 s: x = %.9f m, y = %.9f m", $2, $3}')
check "table6 from the specs equals the CLI's Table 6 run" grep -qF "$expected" "$out/table6.txt"
"$out/quickstart/own_controller" >"$out/own_controller.txt"
check "a hand-written controller closes the loop" grep -q "^balanced: " "$out/own_controller.txt"
"$out/quickstart/run_scenario" "$src/examples/balance_lqr.toml" "$out/run" >"$out/run.txt"
check "the files component reads a scenario and writes a run folder" \
  test -f "$out/run/timeseries.csv" -a -f "$out/run/summary.json"
finish
