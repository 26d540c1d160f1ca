#!/bin/bash
# The one way Iris is measured on the GPU machine (shared/device/README.md):
#   scripts/gpu.sh build        here: configure with nvcc for sm_90, build into .gpu/build, bundle the
#                               libraries and the OpenMPI runtime, and pack it all into
#                               .gpu-carry/bundle.tar.gz (the folder to name in the device's carry)
#   scripts/gpu.sh run [TASKS]  there: unpack, then the tasks: tests (ctest -L gpu) and the parts of
#                               scripts/bench-all.sh: 7.1 7.2 target (all: the three), 7.3, composite
#                               (7.4), pic, insitu (the plugin's overhead and the latency), weak,
#                               ceilings; report: every part not yet measured on this machine, then
#                               the report (an estimated 4-6 of the 10 minutes a device call may
#                               take: give it a call of its own); fresh: forget earlier parts
#                               (default: tests)
# Logs go to $OUT (the device tool's folder that comes back) or ./gpu-logs; bench-all's parts, its
# PERFORMANCE-report.md and figures to $OUT/report, and they stay in .gpu/report between calls to a
# warm machine (so a report can be finished over several calls).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
case "${1:-}" in
build)
  cmake -S . -B .gpu/build -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 > /dev/null
  cmake --build .gpu/build -j"$(nproc)"
  binaries=".gpu/build/apps/iris-render .gpu/build/apps/iris-bench .gpu/build/apps/iris-sim .gpu/build/apps/iris-server .gpu/build/apps/iris-client .gpu/build/tests/iris_tests
            .gpu/build/tests/iris_mpi_tests .gpu/build/tests/iris_sim_tests"
  bash ../shared/device/bundle-libs.sh .gpu $binaries
  [ -d .gpu/mpi ] || bash ../shared/device/pack-mpi-runtime.sh .gpu/mpi
  # Only what runs there travels: the binaries, ctest's files, the libraries; gzip shrinks the
  # device code, so that everything fits the 64 MiB a call may carry.
  mkdir -p .gpu-carry
  files=$(cd .gpu/build && find . -name 'CTestTestfile.cmake' -o -name 'CMakeCache.txt' -o -name '*.sh' -o -name '*.json' | sed 's|^\./|.gpu/build/|')
  # The commit the binaries are built from, for the report (the device's tree may be another checkout).
  git describe --always --dirty > .gpu/build/commit.txt 2> /dev/null || echo unknown > .gpu/build/commit.txt
  tar -czf .gpu-carry/bundle.tar.gz $binaries $files .gpu/build/commit.txt .gpu/lib .gpu/mpi
  du -sh .gpu-carry/bundle.tar.gz
  ;;
run)
  logs=${OUT:-$here/gpu-logs}
  mkdir -p "$logs"
  [ -f .gpu-carry/bundle.tar.gz ] && tar -xzf .gpu-carry/bundle.tar.gz
  export LD_LIBRARY_PATH=$here/.gpu/lib:${LD_LIBRARY_PATH:-}
  [ -f .gpu/mpi/env.sh ] && source .gpu/mpi/env.sh
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader | tee "$logs/card.txt"
  if git rev-parse HEAD > /dev/null 2>&1; then git log -1 --format='%H %cd' | tee "$logs/commit.txt"; fi
  # ctest files hold this build's absolute paths from the build machine: lay the same path here.
  built_at=$(grep -m1 'CMAKE_HOME_DIRECTORY' .gpu/build/CMakeCache.txt | cut -d= -f2)
  if [ "$built_at" != "$here" ] && [ ! -e "$built_at" ]; then mkdir -p "$(dirname "$built_at")"; ln -s "$here" "$built_at"; fi
  status=0
  shift
  parts=() whole=0
  for task in ${@:-tests}; do
    case "$task" in
    tests)
      echo "== tests"
      (cd "$built_at/.gpu/build" && ctest -L gpu --output-on-failure -V) > "$logs/ctest-gpu.log" 2>&1 || status=$?
      grep -E "GpuMatchesCpu|max \|gpu|tests passed|tests failed|Failed|FAILED|PASSED|Skipped|\[  FAILED|passed, " "$logs/ctest-gpu.log" | head -60 ;;
    7.1|7.2|target|7.3|pic|weak|ceilings) parts+=("$task") ;;
    all) parts+=(7.1 7.2 target) ;;
    composite) parts+=(7.4) ;;
    insitu) parts+=(insitu latency) ;;
    report) whole=1 ;;
    fresh) rm -rf .gpu/report ;;
    *) echo "unknown task $task (expected tests, 7.1, 7.2, target, all, 7.3, composite, pic, insitu, weak, ceilings, report, fresh)"; status=2 ;;
    esac
  done
  # One implementation of every measurement: scripts/bench-all.sh, here on the bundle's binaries.
  if [ "$whole" = 1 ] || [ ${#parts[@]} -gt 0 ]; then
    only=()
    if [ "$whole" = 0 ]; then only=(--only "$(IFS=,; echo "${parts[*]}")"); fi
    # Measured straight into $OUT, so that a call cut short still returns the parts it finished;
    # earlier calls' parts come from .gpu/report and go back there.
    mkdir -p "$logs/report" .gpu/report
    cp -r .gpu/report/. "$logs/report/"
    scripts/bench-all.sh --build .gpu/build "${only[@]}" "$logs/report" || status=$?
    rm -rf .gpu/report && cp -r "$logs/report" .gpu/report
  fi
  exit $status
  ;;
*)
  echo "usage: scripts/gpu.sh build | run [tests 7.1 7.2 target all 7.3 composite pic insitu weak ceilings report fresh]" >&2
  exit 2
  ;;
esac
