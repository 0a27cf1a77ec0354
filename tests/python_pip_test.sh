#!/usr/bin/env bash
# `pip install .` as a user does it, offline: a virtual environment that sees Debian's packages
# (numpy, pybind11), Debian's pip, no index; the module is built in BUILD_DIR (TWIP_BUILD_DIR) so
# nothing is compiled twice. Then twip is imported from the environment, in another folder.
#   python_pip_test.sh PYTHON SOURCE_DIR BUILD_DIR OUT_DIR
source "$2/tests/cli_lib.sh"
python=$1 build=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
"$python" -m venv --system-site-packages "$out/venv" >"$out/venv.log" 2>&1
check "a virtual environment is made" test -x "$out/venv/bin/pip"
(cd "$src" && TWIP_BUILD_DIR="$build" "$out/venv/bin/pip" install . \
  >"$out/pip.log" 2>&1)
check "pip install . succeeds offline" test $? -eq 0
cd "$out" || exit 1
"$out/venv/bin/python" - >"$out/import.txt" 2>&1 <<'PY'
import twip
print(twip.__file__)
r = twip.simulate(set={"simulation.duration": 1.0})
print(r.status, len(r.t))
PY
check "the installed package runs" test $? -eq 0
check "it is the environment's copy" grep -q "$out/venv/lib/python" "$out/import.txt"
check "the run completed" grep -q "^completed 101" "$out/import.txt"
"$out/venv/bin/pip" uninstall -y twip >>"$out/pip.log" 2>&1
check "pip uninstall removes it" test $? -eq 0
finish
