#!/bin/bash
# The one way Iris is measured on the GPU machine (shared/device/README.md):
#   scripts/gpu.sh build        here: configure with nvcc for sm_90, build into .gpu/build, bundle the
#                               libraries and the OpenMPI runtime, and pack it all into
#                               .gpu-carry/bundle.tar.gz (the folder to name in the device's carry)
#   scripts/gpu.sh run [SETS]   there: unpack, the gpu-labelled tests, then iris-bench render (default: all)
# Logs go to $OUT (the device tool's folder that comes back) or ./gpu-logs.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
case "${1:-}" in
build)
  cmake -S . -B .gpu/build -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 > /dev/null
  cmake --build .gpu/build -j"$(nproc)"
  binaries=".gpu/build/apps/iris-render .gpu/build/apps/iris-bench .gpu/build/apps/iris-sim .gpu/build/tests/iris_tests
            .gpu/build/tests/iris_mpi_tests $(ls .gpu/build/tests/sim/iris_sim_tests 2>/dev/null || true)"
  bash ../shared/device/bundle-libs.sh .gpu $binaries
  [ -d .gpu/mpi ] || bash ../shared/device/pack-mpi-runtime.sh .gpu/mpi
  # Only what runs there travels: the binaries, ctest's files, the libraries; gzip shrinks the
  # device code, so that everything fits the 64 MiB a call may carry.
  mkdir -p .gpu-carry
  files=$(cd .gpu/build && find . -name 'CTestTestfile.cmake' -o -name 'CMakeCache.txt' -o -name '*.sh' -o -name '*.json' | sed 's|^\./|.gpu/build/|')
  tar -czf .gpu-carry/bundle.tar.gz $binaries $files .gpu/lib .gpu/mpi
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
  (cd "$built_at/.gpu/build" && ctest -L gpu --output-on-failure -V) > "$logs/ctest-gpu.log" 2>&1 || status=$?
  grep -E "GpuMatchesCpu|max \|gpu|tests passed|tests failed|Failed|FAILED|PASSED|Skipped|\[  FAILED" "$logs/ctest-gpu.log" | head -40
  shift
  for set in ${@:-7.1 7.2 target}; do
    .gpu/build/apps/iris-bench render --set "$set" --repeat 20 --options-too | tee -a "$logs/bench-render.log"
  done
  exit $status
  ;;
*)
  echo "usage: scripts/gpu.sh build | run [7.1 7.2 target ...]" >&2
  exit 2
  ;;
esac
