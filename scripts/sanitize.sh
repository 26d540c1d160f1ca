#!/bin/bash
# The CPU test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CUDA off) in build-asan/.
# Any sanitizer report fails its test (UBSan does not recover). IRIS_SANITIZE_SKIP_TARGETS (names)
# are not built: scripts/test.sh leaves out the fuzz targets that scripts/fuzz.sh has just run every
# seed and kept crash of under clang's ASan + UBSan (and their fuzz_replay_ tests with them).
#   scripts/sanitize.sh [CTEST ARGS...]   e.g. scripts/sanitize.sh -R openpmd
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-asan
mkdir -p "$build"
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# -O1 and line tables only, as in tsan.sh: the same file:line stacks for a good part less to
# compile and link than -O2 -g (this build is the longest stage of CI).
cmake -S . -B "$build" -DIRIS_ENABLE_CUDA=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
targets=""
if [ -n "${IRIS_SANITIZE_SKIP_TARGETS:-}" ]; then
  # Every target but those (the names Makefile's help lists, less its own utility targets).
  for t in $(cmake --build "$build" --target help | awk '$1 == "..." {print $2}'); do
    case " all clean depend edit_cache rebuild_cache test install list_install_components $IRIS_SANITIZE_SKIP_TARGETS " in
      *" $t "*) ;;
      *) targets="$targets $t" ;;
    esac
  done
  targets="--target$targets"
fi
# shellcheck disable=SC2086
cmake --build "$build" -j"$(nproc)" $targets > "$build/build.log" 2>&1 || { tail -50 "$build/build.log"; exit 1; }
# Leaks: Open MPI unloads its plugins before LeakSanitizer looks, so leaks in every process that
# starts MPI (the mpirun tests, iris-render) have no module a suppression could name. The leak
# check is therefore off here; the fuzz targets (no MPI) check Iris's parsers for leaks.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$build"
ctest -L cpu --output-on-failure -j3 --timeout 1200 "$@"  # -j3 on two cores: scripts/test.sh says why
