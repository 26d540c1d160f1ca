#!/bin/bash
# Runs a command with every CPU kept busy by a hog beside it (`yes > /dev/null`, one per CPU, at
# normal priority), and stops the hogs whatever the command does. scripts/test.sh runs the tests
# labelled "timing" (the message layer, the server, the plugin's link, the end-to-end and fault tests:
# the ones that wait on other processes or threads) once more this way, so that a test that holds
# only on an idle machine fails in CI instead of on a user's loaded one (issue 22).
#   scripts/under-load.sh COMMAND [ARGS...]     e.g. scripts/under-load.sh ctest -L timing
set -euo pipefail
hogs=()
stop_hogs() {
  for p in "${hogs[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${hogs[@]}"; do wait "$p" 2> /dev/null || true; done
}
trap stop_hogs EXIT
trap 'exit 130' INT TERM
for _ in $(seq "$(nproc)"); do
  yes > /dev/null &
  hogs+=($!)
done
"$@"
