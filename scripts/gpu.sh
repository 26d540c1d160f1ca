#!/bin/bash
# The one way Iris is measured on the GPU machine (shared/device/README.md):
#   scripts/gpu.sh build        here: configure with nvcc for sm_90, build into .gpu/build, bundle the
#                               libraries and the OpenMPI runtime, and pack it all into
#                               .gpu-carry/bundle.tar.gz (the folder to name in the device's carry)
#   scripts/gpu.sh run [TASKS]  there: unpack, then the tasks: tests (ctest -L gpu), 7.1 7.2 target
#                               (iris-bench render), composite, insitu, pic (default: all of them)
# Logs go to $OUT (the device tool's folder that comes back) or ./gpu-logs.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
case "${1:-}" in
build)
  cmake -S . -B .gpu/build -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 > /dev/null
  cmake --build .gpu/build -j"$(nproc)"
  binaries=".gpu/build/apps/iris-render .gpu/build/apps/iris-bench .gpu/build/apps/iris-sim .gpu/build/apps/iris-server .gpu/build/apps/iris-client .gpu/build/tests/iris_tests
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
  bench=.gpu/build/apps/iris-bench
  shift
  for task in ${@:-tests 7.1 7.2 target composite insitu pic}; do
    echo "== $task"
    case "$task" in
    tests)
      (cd "$built_at/.gpu/build" && ctest -L gpu --output-on-failure -V) > "$logs/ctest-gpu.log" 2>&1 || status=$?
      grep -E "GpuMatchesCpu|max \|gpu|tests passed|tests failed|Failed|FAILED|PASSED|Skipped|\[  FAILED|passed, " "$logs/ctest-gpu.log" | head -60 ;;
    7.1|7.2|target|all)
      $bench render --set "$task" --repeat 20 --options-too | tee -a "$logs/bench-render.log" ;;
    composite)
      # 8 ranks sharing the one GPU: the resident path (blending kernels, pinned staging) and the host path.
      for how in --resident ""; do
        mpirun -np 8 $bench composite --repeat 10 $how | tee -a "$logs/bench-composite.log"
      done ;;
    insitu)
      # The plugin's cost: iris-sim's step rate with a frame every step (1024x1024, to a real server on
      # loopback) against none; then the command-to-frame latency at 512^2, 1024^2 and 1920x1080
      # (iris-client latency: camera commands one after another while the simulation is paused).
      .gpu/build/apps/iris-server --sim-port 0 --http-port 0 --token gpu > "$logs/server.log" 2>&1 &
      server=$!
      sleep 1
      port=$(awk '/^sim-port/ {print $2}' "$logs/server.log")
      http=$(awk '/^http-port/ {print $2}' "$logs/server.log")
      sim() {
        mpirun -np 2 .gpu/build/apps/iris-sim --scenario lwfa -d 1 2 1 -g 128 512 128 --backend cuda --progress 1000 \
          --insitu.serverport "$port" --insitu.name "gpu$1x$2" --insitu.imagewidth "$1" --insitu.imageheight "$2" "${@:3}"
      }
      for period in 0 1; do
        t0=$(date +%s.%N)
        sim 1024 1024 -s 300 --insitu.period $period > "$logs/sim-period-$period.log" 2>&1 || true
        t1=$(date +%s.%N)
        echo "insitu.period $period: 300 steps in $(awk "BEGIN {print $t1 - $t0}") s; $(tail -1 "$logs/sim-period-$period.log")" |
          tee -a "$logs/insitu.log"
      done
      for size in "512 512" "1024 1024" "1920 1080"; do
        set -- $size
        sim "$1" "$2" -s 1000000 --insitu.period 1 > "$logs/sim-$1x$2.log" 2>&1 &
        simpid=$!
        client=".gpu/build/apps/iris-client --server http://127.0.0.1:$http --token gpu"
        for _ in $(seq 100); do $client list 2> /dev/null | grep -q "^gpu$1x$2 " && break; sleep 0.2; done
        $client --sim "gpu$1x$2" send SimPause > /dev/null
        $client --sim "gpu$1x$2" latency --count 50 2>&1 | sed "s/^/$1x$2 paused: /" | tee -a "$logs/insitu.log"
        kill $simpid; wait $simpid 2> /dev/null || true
      done
      kill $server ;;
    pic)
      $bench pic 2>&1 | tee -a "$logs/bench-pic.log" || true ;;
    *)
      echo "unknown task $task" ;;
    esac
  done
  exit $status
  ;;
*)
  echo "usage: scripts/gpu.sh build | run [tests 7.1 7.2 target composite insitu pic]" >&2
  exit 2
  ;;
esac
