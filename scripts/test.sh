#!/bin/bash
# All tests: installs what is missing, builds, runs ctest (GPU tests report "skipped" without a GPU).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage says how long it took: CI has 2 cores and 90 minutes, and the aim is under 30 (what
# each stage costs: README.md, "Tests").
timed() {
  local start=$SECONDS
  "$@"
  echo "test.sh: '$*' took $((SECONDS - start)) s"
}
timed scripts/install-deps.sh
timed scripts/build.sh
# Three tests at a time on two cores: much of the suite waits (on sockets, between polls, for mpirun
# to start), which a third test fills; the tests that must run alone say so (RUN_SERIAL).
(cd build && timed ctest --output-on-failure -j3 --timeout 1200)
# The tests that wait on other threads and processes (label "timing": the message layer, the server,
# the plugin's link, end to end and the faults) once more with a CPU hog on every core beside them
# (IRIS_LOAD=0 skips): a test that holds only on an idle machine fails here, not on a user's.
if [ "${IRIS_LOAD:-1}" != 0 ]; then
  (cd build && timed ../scripts/under-load.sh ctest -L timing --output-on-failure -j2 --timeout 600)
fi

# Hardening (docs/SECURITY.md), after the plain suite. Each fuzz target for IRIS_FUZZ_SECONDS
# (default 20, two at a time; 0 skips), then the CPU suite under ASan + UBSan (IRIS_SANITIZE=0
# skips, =all keeps everything), then the threaded parts under ThreadSanitizer (IRIS_TSAN=0 skips).
# What the ASan + UBSan pass leaves out by default, each run in full by the plain suite above:
#  - the compositing rank sweep but 1, 3 and 4 ranks, which reach every strategy's code, folding
#    included (the other counts add minutes under ASan, not paths);
#  - the long physics validations and the scenario runs at the demo's size, whose kernels sim_unit,
#    sim_thermal, sim_absorber and sim_mpi_8 run too;
#  - soak_attack: its server paths are those of server_attack and soak, both run;
#  - the browser test and the web client's unit test: what they add to the e2e tests (the same
#    server and simulation paths) is JavaScript, which no sanitizer sees;
#  - bench_all_quick: its C++ is that of iris_bench_smoke, iris_bench_pic_smoke and the e2e tests;
#    what it adds is the script and the report;
#  - the replays of the fuzzed targets (and their build): fuzzing has just run every seed and kept
#    crash of them under clang's ASan + UBSan.
skip_targets="fuzz_seeds" replays=""
if [ "${IRIS_FUZZ_SECONDS:-20}" != 0 ]; then
  timed scripts/fuzz.sh "${IRIS_FUZZ_SECONDS:-20}"
  for t in $(scripts/fuzz.sh --list); do
    skip_targets="$skip_targets fuzz_$t"
    replays="$replays${replays:+|}$t"
  done
fi
case "${IRIS_SANITIZE:-1}" in
  0) ;;
  all) timed scripts/sanitize.sh ;;
  *) IRIS_SANITIZE_SKIP_TARGETS=$skip_targets timed scripts/sanitize.sh \
       -E "mpi_composite_[2568]\$|sim_(langmuir|weibel|khi|vacuum|lwfa|scenarios)\$|^soak_attack\$|^browser_client\$|^web_client_unit\$|^bench_all_quick\$${replays:+|^fuzz_replay_($replays)\$}" ;;
esac
if [ "${IRIS_TSAN:-1}" != 0 ]; then timed scripts/tsan.sh; fi
echo "test.sh: all passed in $SECONDS s"
