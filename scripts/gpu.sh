#!/bin/bash
# The one way Iris is measured on the GPU machine (shared/device/README.md):
#   scripts/gpu.sh build        here: configure with nvcc for sm_90, build, bundle the libraries into .gpu
#   scripts/gpu.sh run [SETS]   there: the gpu-labelled tests, then iris-bench render (default: all)
# Logs go to $OUT (the device tool's folder that comes back) or ./gpu-logs.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
case "${1:-}" in
build)
  cmake -S . -B .gpu/build -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 > /dev/null
  cmake --build .gpu/build -j"$(nproc)"
  bash ../shared/device/bundle-libs.sh .gpu .gpu/build/apps/iris-render .gpu/build/apps/iris-bench .gpu/build/tests/iris_tests
  # Only what runs there travels: no objects, archives or CMake's own scratch.
  find .gpu/build \( -name '*.o' -o -name '*.a' \) -delete
  find .gpu/build -name CMakeFiles -type d -prune -exec rm -rf {} +
  rm -f .gpu/build/tests/iris_mpi_tests
  du -sh .gpu
  ;;
run)
  logs=${OUT:-$here/gpu-logs}
  mkdir -p "$logs"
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
