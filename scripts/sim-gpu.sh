#!/bin/bash
# The simulation on the GPU machine (shared/device/README.md), the same way every time:
#   scripts/sim-gpu.sh build        here: CUDA build (sm_90) in build-cuda, binaries + libraries + MPI into .gpu/sim
#   scripts/sim-gpu.sh run          there: GPU validation (one rank, large sizes; 8 ranks sharing the GPU),
#                                   then iris-bench pic; logs to $OUT (or ./gpu-logs)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
case "${1:-}" in
build)
  cmake -S . -B build-cuda -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 > /dev/null
  cmake --build build-cuda -j"${JOBS:-2}" --target iris-sim iris_sim_tests iris-bench
  rm -rf .gpu/sim && mkdir -p .gpu/sim/bin
  cp build-cuda/apps/iris-sim build-cuda/apps/iris-bench build-cuda/tests/iris_sim_tests .gpu/sim/bin/
  bash ../shared/device/bundle-libs.sh .gpu/sim .gpu/sim/bin/*
  [ -d .gpu/sim/mpi ] || bash ../shared/device/pack-mpi-runtime.sh .gpu/sim/mpi
  du -sh .gpu/sim
  ;;
run)
  logs=${OUT:-$here/gpu-logs}
  mkdir -p "$logs"
  source .gpu/sim/mpi/env.sh
  export LD_LIBRARY_PATH=$here/.gpu/sim/lib:${LD_LIBRARY_PATH:-}
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | tee "$logs/card.txt"
  bin=.gpu/sim/bin
  status=0
  IRIS_TEST_BACKEND=cuda IRIS_SIM_TEST_LARGE=1 $bin/iris_sim_tests --gtest_filter=-GaussLaw.*:Decomposition.*:MovingWindow.* 2>&1 | tee "$logs/sim-gpu.log" || status=1
  IRIS_TEST_BACKEND=cuda OMP_NUM_THREADS=1 mpirun --oversubscribe -np 8 $bin/iris_sim_tests \
    --gtest_filter='GaussLaw.*:Decomposition.*:MovingWindow.*' 2>&1 | tee "$logs/sim-gpu-mpi.log" || status=1
  $bin/iris-bench pic --backend cuda --repeat "${STEPS:-20}" 2>&1 | tee "$logs/bench-pic.log" || status=1
  exit $status
  ;;
*)
  echo "usage: scripts/sim-gpu.sh build | run" >&2
  exit 2
  ;;
esac
