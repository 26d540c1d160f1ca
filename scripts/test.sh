#!/bin/bash
# All tests: installs what is missing, builds, runs ctest (GPU tests report "skipped" without a GPU).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage says how long it took: CI has 2 cores and 90 minutes, and the aim is under 30.
timed() {
  local start=$SECONDS
  "$@"
  echo "test.sh: '$*' took $((SECONDS - start)) s"
}
timed scripts/install-deps.sh
timed scripts/build.sh
(cd build && timed ctest --output-on-failure -j2 --timeout 1200)

# Hardening (docs/SECURITY.md), after the plain suite. Each fuzz target for IRIS_FUZZ_SECONDS
# (default 20; 0 skips), then the CPU suite under ASan + UBSan (IRIS_SANITIZE=0 skips, =all keeps
# the whole compositing rank sweep: by default 1, 3 and 4 ranks, which reach every strategy's code,
# folding included; the other counts add minutes under ASan, not paths; likewise the long physics
# validations, whose kernels sim_unit, sim_thermal and sim_mpi_8 run too), then the threaded parts
# under ThreadSanitizer (IRIS_TSAN=0 skips).
if [ "${IRIS_FUZZ_SECONDS:-20}" != 0 ]; then timed scripts/fuzz.sh "${IRIS_FUZZ_SECONDS:-20}"; fi
case "${IRIS_SANITIZE:-1}" in
  0) ;;
  all) timed scripts/sanitize.sh ;;
  *) timed scripts/sanitize.sh -E 'mpi_composite_[2568]$|sim_(langmuir|weibel|khi|vacuum)$' ;;
esac
if [ "${IRIS_TSAN:-1}" != 0 ]; then timed scripts/tsan.sh; fi
echo "test.sh: all passed in $SECONDS s"
