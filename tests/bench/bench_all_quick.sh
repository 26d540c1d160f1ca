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
# A --deadline already near starts nothing: the parts are left for the next run (status 3), and the
# ones measured above stay as they were.
before=$(cat "$work"/parts/*.jsonl | md5sum)
set +e
"$here/../../scripts/bench-all.sh" --quick --only 7.1,pic --deadline "$(date +%s)" --build "$build" "$work" > "$work.deadline" 2>&1
status=$?
set -e
[ "$status" = 3 ] || { echo "FAIL: bench-all.sh under a past --deadline exited $status, expected 3:"; cat "$work.deadline"; exit 1; }
grep -q "parts left for the next run (the --deadline): 7.1 pic" "$work.deadline" || { echo "FAIL: no line naming the parts left:"; cat "$work.deadline"; exit 1; }
[ "$(cat "$work"/parts/*.jsonl | md5sum)" = "$before" ] || { echo "FAIL: a part was changed under a past --deadline"; exit 1; }
# A part the deadline cuts short is not kept (7.1 takes seconds even at --quick sizes; allowed to
# start with 2 s left).
rm -f "$work/parts/7.1.jsonl"
set +e
IRIS_BENCH_MIN_SECONDS=0 "$here/../../scripts/bench-all.sh" --quick --only 7.1 --deadline "$(($(date +%s) + 2))" \
  --build "$build" "$work" > "$work.cut" 2>&1
status=$?
set -e
[ "$status" = 3 ] || { echo "FAIL: 7.1 under a 2 s --deadline exited $status, expected 3:"; cat "$work.cut"; exit 1; }
grep -q "7.1: cut short by the --deadline" "$work.cut" || { echo "FAIL: no line for the part cut short:"; cat "$work.cut"; exit 1; }
[ ! -f "$work/parts/7.1.jsonl" ] && [ ! -f "$work/parts/7.1.jsonl.partial" ] || { echo "FAIL: a part cut short by the --deadline was kept"; exit 1; }
echo "bench_all_quick: ok"
