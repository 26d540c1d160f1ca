#!/bin/bash
# The one way Iris is measured on the GPU machine (shared/device/README.md):
#   scripts/gpu.sh build        here: configure with nvcc for sm_90, build into .gpu/build, bundle the
#                               libraries and the OpenMPI runtime, and pack it all into
#                               .gpu-carry/bundle.tar.gz (the folder to name in the device's carry)
#   scripts/gpu.sh run [TASKS]  there: unpack, then the tasks: tests (ctest -L gpu), 7.1 7.2 target
#                               (iris-bench render), composite, insitu, pic (default: these), scaling
#                               (table 7.4 over 2-16 ranks), sanitizer (compute-sanitizer)
# Logs go to $OUT (the device tool's folder that comes back) or ./gpu-logs.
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
      for how in --resident "--resident --finished" "--resident --finished --float16" ""; do
        mpirun -np 8 $bench composite --repeat 10 $how | tee -a "$logs/bench-composite.log"
      done ;;
    insitu)
      # The plugin's cost on one H100 (one rank, as a simulation fills one GPU per rank): iris-sim's
      # step rate with a 1024x1024 frame every step, to a real server on loopback, against none; at
      # the demo's grid and at the PIC benchmark's full-GPU grid. Then the command-to-frame latency at
      # 512^2, 1024^2 and 1920x1080 (iris-client latency: camera commands one after another while
      # the simulation is paused). --bind-to none: rank 0's encoder thread needs a core of its own.
      .gpu/build/apps/iris-server --sim-port 0 --http-port 0 --token gpu > "$logs/server.log" 2>&1 &
      server=$!
      sleep 1
      port=$(awk '/^sim-port/ {print $2}' "$logs/server.log")
      http=$(awk '/^http-port/ {print $2}' "$logs/server.log")
      sim() {
        ranks=$1 grid=$2
        shift 2
        mpirun --bind-to none -np "$ranks" .gpu/build/apps/iris-sim --scenario lwfa -d 1 "$ranks" 1 -g $grid --backend cuda \
          --progress 1000 --insitu.serverport "$port" "$@"
      }
      for case in "1:128 512 128:300" "2:128 512 128:300" "1:256 1024 256:100"; do
        IFS=: read -r ranks grid steps <<< "$case"
        for period in 0 1; do
          name="overhead-$ranks-${grid// /x}-$period"
          t0=$(date +%s.%N)
          sim "$ranks" "$grid" -s "$steps" --insitu.period $period --insitu.name "$name" \
            --insitu.imagewidth 1024 --insitu.imageheight 1024 > "$logs/sim-$name.log" 2>&1 || true
          t1=$(date +%s.%N)
          echo "$ranks ranks, grid $grid, insitu.period $period: $steps steps in $(awk "BEGIN {print $t1 - $t0}") s; $(grep 'steps/s\|insitu:' "$logs/sim-$name.log" | tail -3 | tr '\n' ' ')" |
            tee -a "$logs/insitu.log"
        done
      done
      for size in "512 512" "1024 1024" "1920 1080"; do
        set -- $size
        sim 1 "128 512 128" -s 1000000 --insitu.period 1 --insitu.name "latency$1x$2" \
          --insitu.imagewidth "$1" --insitu.imageheight "$2" > "$logs/sim-$1x$2.log" 2>&1 &
        simpid=$!
        client=".gpu/build/apps/iris-client --server http://127.0.0.1:$http --token gpu"
        for _ in $(seq 150); do $client list 2> /dev/null | grep -q "^latency$1x$2 .* running" && break; sleep 0.2; done
        $client --sim "latency$1x$2" send SimPause > /dev/null || true
        $client --sim "latency$1x$2" latency --count 50 2>&1 | sed "s/^/$1x$2 paused: /" | tee -a "$logs/insitu.log" || true
        kill $simpid; wait $simpid 2> /dev/null || true
      done
      kill $server ;;
    pic)
      $bench pic 2>&1 | tee -a "$logs/bench-pic.log" || true ;;
    scaling)
      # Table 7.4: compositing time against rank count (all ranks on the one GPU; host and resident).
      for ranks in 2 4 8 16; do
        for how in --resident ""; do
          timeout 120 mpirun --oversubscribe -np $ranks $bench composite --repeat 10 $how 2>&1 |
            sed "s/^/p=$ranks $how: /" | tee -a "$logs/bench-composite-scaling.log" || true
        done
      done ;;
    sanitizer)
      # compute-sanitizer over the GPU comparisons and the GPU simulation's short tests: memcheck
      # (out-of-bounds, misaligned, leaks of device memory), racecheck and synccheck.
      cs=$(command -v compute-sanitizer || echo /usr/local/cuda/bin/compute-sanitizer)
      export IRIS_TEST_BACKEND=cuda
      for tool in memcheck racecheck synccheck; do
        extra=""
        [ "$tool" = memcheck ] && extra="--leak-check full"
        timeout 240 "$cs" --tool $tool $extra --error-exitcode 3 .gpu/build/tests/iris_tests --gtest_filter='GpuMatchesCpu.*' \
          > "$logs/sanitizer-$tool-render.log" 2>&1; echo "compute-sanitizer $tool render: rc $?" | tee -a "$logs/sanitizer.log"
        timeout 240 "$cs" --tool $tool $extra --error-exitcode 3 .gpu/build/tests/iris_sim_tests \
          --gtest_filter='Shapes.*:Pushers.*:Laser.*:CommandLine.*:Thermal.*' > "$logs/sanitizer-$tool-sim.log" 2>&1
        echo "compute-sanitizer $tool sim: rc $?" | tee -a "$logs/sanitizer.log"
        grep -h "ERROR SUMMARY\|LEAK SUMMARY\|RACECHECK SUMMARY\|tests ran\|PASSED\|FAILED" "$logs/sanitizer-$tool-"*.log | tee -a "$logs/sanitizer.log"
      done ;;
    *)
      echo "unknown task $task" ;;
    esac
  done
  exit $status
  ;;
*)
  echo "usage: scripts/gpu.sh build | run [tests 7.1 7.2 target composite insitu pic scaling sanitizer]" >&2
  exit 2
  ;;
esac
