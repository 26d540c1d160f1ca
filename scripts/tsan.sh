#!/bin/bash
# ThreadSanitizer over the threaded parts (CUDA off) in build-tsan/: the message layer and the
# simulation's link (SimLink: its sending thread, bounded queues, reconnects), the server (Asio
# with several I/O threads, viewer strands, the registry) with its clients, the plugin's steering,
# and the server end to end with a real iris-sim (one rank, the plugin and its link's thread).
# These are the tests labelled "threads". Any report fails its test (halt_on_error); suppressions
# (scripts/tsan.supp) are for third-party code only.
#   scripts/tsan.sh [CTEST ARGS...]   e.g. scripts/tsan.sh -R server
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-tsan
mkdir -p "$build"
# -O1 and line tables only: a quarter less to compile and link than -O2 -g, the same file:line
# stacks. -Wno-tsan: Asio's fenced blocks warn that TSan does not model fences; its handlers are
# ordered by the scheduler's mutex, which TSan does see.
flags="-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan"
cmake -S . -B "$build" -DIRIS_ENABLE_CUDA=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
# Only what the "threads" tests run.
cmake --build "$build" -j"$(nproc)" --target iris_net_tests iris_server_tests iris_insitu_tests iris-server iris-client iris-sim \
  > "$build/build.log" 2>&1 || { tail -50 "$build/build.log"; exit 1; }
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:history_size=4:suppressions=$PWD/scripts/tsan.supp"
cd "$build"
ctest -L threads --output-on-failure -j2 --timeout 600 "$@"
