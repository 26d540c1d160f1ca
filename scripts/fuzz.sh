#!/bin/bash
# Fuzzing: builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan, CUDA off) into build-fuzz/
# and runs each for SECONDS (default 60), starting from its seed corpus fuzz/corpus/<target> and its
# kept crashes fuzz/regressions/<target> (every one of them runs first, so that this pass replays
# what ctest's fuzz_replay_<target> does, under clang's ASan + UBSan).
# Fails on a crash, a sanitizer report, a leak, a hang (one input over 10 s) or an input needing
# over 2 GB; the input is kept in build-fuzz/crashes/<target>/ (copy it to fuzz/regressions/<target>/
# once fixed: ctest replays those). New interesting inputs gather in build-fuzz/corpus/<target>/.
# Targets run IRIS_FUZZ_JOBS at a time (default: one per CPU; each fuzzer is one process).
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#   scripts/fuzz.sh --list        the default targets
set -euo pipefail
cd "$(dirname "$0")/.."
default_targets="scene expression transfer_function paraview raw pfm openpmd framing payloads client_messages steering"  # openpmd_hdf5: by hand only (docs/SECURITY.md)
if [ "${1:-}" = --list ]; then echo "$default_targets"; exit 0; fi
seconds="${1:-60}"
shift || true
targets="${*:-$default_targets}"
build=build-fuzz
mkdir -p "$build"
CC=clang CXX=clang++ cmake -S . -B "$build" -DIRIS_FUZZ=ON -DIRIS_ENABLE_CUDA=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
names=""
for t in $targets; do names="$names fuzz_$t"; done
# shellcheck disable=SC2086
cmake --build "$build" -j"$(nproc)" --target $names > "$build/build.log" 2>&1 || { tail -50 "$build/build.log"; exit 1; }

# fuzz_one TARGET: runs one target for $seconds; its one-line result goes to $build/fuzz_TARGET.result.
fuzz_one() {
  local t=$1 options="-rss_limit_mb=2048" log="$build/fuzz_$1.log" start runs cov
  mkdir -p "$build/corpus/$t" "$build/crashes/$t"
  export ASAN_OPTIONS="" LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp"
  case "$t" in
    scene | expression | transfer_function | paraview) options="$options -dict=fuzz/json.dict" ;;
    client_messages | steering)
      cat fuzz/json.dict fuzz/messages.dict > "$build/$t.dict"
      options="$options -dict=$build/$t.dict" ;;
    # libhdf5 sizes its metadata cache from the file: a malformed file makes it ask for hundreds of
    # GB, which the real malloc refuses and libhdf5 reports as an error. Let the sanitizer's
    # allocator refuse it the same way instead of counting it as a crash (libFuzzer then
    # still fails on an input that really holds over 2 GB).
    openpmd) options="$options -malloc_limit_mb=1048576"; export ASAN_OPTIONS="allocator_may_return_null=1" ;;
  esac
  local corpora="$build/corpus/$t fuzz/corpus/$t"  # new inputs go to the first only
  [ -d "fuzz/regressions/$t" ] && corpora="$corpora fuzz/regressions/$t"
  start=$(date +%s)
  # shellcheck disable=SC2086
  if "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -print_final_stats=1 \
      -artifact_prefix="$build/crashes/$t/" $options $corpora > "$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
    echo "fuzz $t: ok, $runs inputs in $(( $(date +%s) - start )) s, $cov" > "$build/fuzz_$t.result"
  else
    { echo "fuzz $t: FAILED (log $log, input in $build/crashes/$t/)"
      grep -E "ERROR|SUMMARY|runtime error|property violated" "$log" | head -5 || tail -20 "$log"; } > "$build/fuzz_$t.result"
    return 1
  fi
}

jobs=${IRIS_FUZZ_JOBS:-$(nproc)}
running=0
for t in $targets; do
  rm -f "$build/fuzz_$t.result"
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait || true
failed=""
for t in $targets; do
  cat "$build/fuzz_$t.result" 2> /dev/null || echo "fuzz $t: no result"
  grep -q '^fuzz [a-z_]*: ok' "$build/fuzz_$t.result" 2> /dev/null || failed="$failed $t"
done
[ -z "$failed" ] || { echo "fuzzing failed:$failed"; exit 1; }
