#!/bin/bash
# The one way Iris is measured on the GPU machine (shared/device/README.md):
#   scripts/gpu.sh build        here: configure with nvcc for sm_90, build into .gpu/build, bundle the
#                               libraries and the OpenMPI runtime, and pack it all into
#                               .gpu-carry/bundle.tar.gz (the folder to name in the device's carry)
#   scripts/gpu.sh run [TASKS]  there: unpack, then the tasks: tests (ctest -L gpu), sanitizer
#                               (compute-sanitizer memcheck, racecheck, synccheck), frames (the demo
#                               and the thesis-size bubble with iris-server, frames saved) and the parts of
#                               scripts/bench-all.sh: 7.1 7.2 target (all: the three), 7.3, composite
#                               (7.4), pic, insitu (the plugin's overhead and the latency), weak,
#                               ceilings; report: every part not yet measured on this machine, then
#                               the report (give it a call of its own: it stops 540 s after the
#                               start, IRIS_GPU_SECONDS, and a second call on the same warm
#                               machine measures what is left); fresh: forget earlier parts
#                               (default: tests)
# Logs go to $OUT (the device tool's folder that comes back) or ./gpu-logs; bench-all's parts, its
# PERFORMANCE-report.md and figures to $OUT/report.tgz (one archive: the tool returns a limited
# number of files), and they stay in .gpu/report between calls to a warm machine (so a report can
# be finished over several calls). Here: tar -xzf OUT/report.tgz; python3 bench/splice_report.py
# report docs/PERFORMANCE.md.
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
  started=$(date +%s)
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
    sanitizer)
      # compute-sanitizer over the GPU comparisons and the GPU simulation's short tests: memcheck
      # (out-of-bounds, misaligned, leaks of device memory), racecheck and synccheck.
      echo "== sanitizer"
      cs=$(command -v compute-sanitizer || echo /usr/local/cuda/bin/compute-sanitizer)
      for tool in memcheck racecheck synccheck; do
        extra=""
        [ "$tool" = memcheck ] && extra="--leak-check full"
        # racecheck and synccheck slow the simulation's atomics ~100x: its short tests only.
        sim="Shapes.*:Pushers.*:Laser.*:CommandLine.*:Thermal.*"
        [ "$tool" = memcheck ] || sim="Shapes.*:Pushers.*:CommandLine.*:Laser.*"
        for suite in "iris_tests GpuMatchesCpu.*" "iris_sim_tests $sim"; do
          set -- $suite
          IRIS_TEST_BACKEND=cuda timeout 240 "$cs" --tool $tool $extra --error-exitcode 3 ".gpu/build/tests/$1" \
            --gtest_filter="$2" > "$logs/sanitizer-$tool-$1.log" 2>&1
          echo "compute-sanitizer $tool $1 ($2): rc $?" | tee -a "$logs/sanitizer.log"
          grep -h "ERROR SUMMARY\|LEAK SUMMARY\|RACECHECK SUMMARY\|PASSED\|FAILED" "$logs/sanitizer-$tool-$1.log" | tee -a "$logs/sanitizer.log"
        done
      done ;;
    frames)
      # What a user sees on the GPU: the demo (scripts/demo-args.sh cuda) and the bubble at the
      # thesis's size (256 x 1024 x 256, the parameters of LaserWakefield.NonlinearBubble*), each
      # with iris-server on loopback; frames saved by iris-client at a few steps come back in
      # $OUT/frames.tgz, the simulations' logs beside them.
      echo "== frames"
      mkdir -p "$logs/frames"
      b=.gpu/build/apps
      "$b/iris-server" --sim-port 0 --http-port 0 --token gpu-frames --sim-token-file "$logs/frames/sim-token" > "$logs/frames/server.log" 2>&1 &
      server=$!
      for _ in $(seq 100); do grep -q "^http-port" "$logs/frames/server.log" && break; sleep 0.1; done
      sim_port=$(awk '$1 == "sim-port" { print $2 }' "$logs/frames/server.log")
      url=http://127.0.0.1:$(awk '$1 == "http-port" { print $2 }' "$logs/frames/server.log")
      read -r -a demo <<< "$(scripts/demo-args.sh cuda 1)"
      bubble=(--scenario lwfa -m -g 256 1024 256 --cell 0.1e-6 0.05e-6 0.1e-6 --density 5.03e25 --ppc 1 --a0 4
              --duration 3e-15 --waist 3e-6 --plasma.start 2e-6 --plasma.ramp 2e-6 --focus 4e-6 --backend cuda
              --insitu.period 1 --insitu.imagewidth 1280 --insitu.imageheight 720)
      for run in demo bubble; do
        if [ $run = demo ]; then args=("${demo[@]}" -s 700); at="150 300 450 650"; else args=("${bubble[@]}" -s 800); at="300 500 700 790"; fi
        "$b/iris-sim" "${args[@]}" --progress 5 --output "$logs/frames/$run-output" --insitu.serverport "$sim_port" \
          --insitu.tokenfile "$logs/frames/sim-token" --insitu.name $run > "$logs/frames/$run.log" 2>&1 &
        sim=$!
        for step in $at; do
          while kill -0 $sim 2> /dev/null; do
            now=$("$b/iris-client" --server "$url" list 2> /dev/null | awk -v n=$run '$1 == n { print $4 }')
            [ -n "$now" ] && [ "$now" -ge "$step" ] && break
            sleep 0.5
          done
          "$b/iris-client" --server "$url" --sim $run save --frames 1 --out "$logs/frames/$run-$step/" >> "$logs/frames/client.log" 2>&1 || true
        done
        wait $sim || echo "$run: iris-sim exited with $?"
        tail -3 "$logs/frames/$run.log"
      done
      kill $server 2> /dev/null || true
      (cd "$logs" && tar -czf frames.tgz frames && rm -rf frames) ;;
    fresh) rm -rf .gpu/report ;;
    *) echo "unknown task $task (expected tests, sanitizer, frames, 7.1, 7.2, target, all, 7.3, composite, pic, insitu, weak, ceilings, report, fresh)"; status=2 ;;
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
    # A device call may take 600 s: bench-all stops IRIS_GPU_SECONDS (default 540) after this
    # script started, so that what it finished is still copied back and packed; the parts it cut
    # short or did not start are measured by the next call (exit status 3).
    deadline=$((started + ${IRIS_GPU_SECONDS:-540}))
    scripts/bench-all.sh --build .gpu/build --deadline "$deadline" "${only[@]}" "$logs/report" || status=$?
    rm -rf .gpu/report && cp -r "$logs/report" .gpu/report
    # The device tool returns only so many files from $OUT: the whole report folder travels as one
    # archive, and the page itself beside it.
    (cd "$logs" && tar -czf report.tgz report && cp report/PERFORMANCE-report.md . 2> /dev/null; rm -rf report)
  fi
  exit $status
  ;;
*)
  echo "usage: scripts/gpu.sh build | run [tests sanitizer frames 7.1 7.2 target all 7.3 composite pic insitu weak ceilings report fresh]" >&2
  exit 2
  ;;
esac
