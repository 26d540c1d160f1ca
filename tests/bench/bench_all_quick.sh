#!/bin/bash
# ctest bench_all_quick: the one evaluation command, every part at tiny sizes on the CPU (real
# mpirun, a real iris-server and iris-sim on loopback), then its report checked.
#   bench_all_quick.sh BUILD_DIR WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1 work=$2
rm -rf "$work"
# Bad arguments are refused with one line before anything runs.
if "$here/../../scripts/bench-all.sh" --quick --only 7.1,nonsense --build "$build" "$work" 2> "$work.err"; then
  echo "FAIL: bench-all.sh accepted an unknown part"; exit 1
fi
grep -q "unknown part 'nonsense'" "$work.err" || { echo "FAIL: no clear line for an unknown part:"; cat "$work.err"; exit 1; }
"$here/../../scripts/bench-all.sh" --quick --build "$build" "$work"
python3 "$here/check_report.py" "$work"
