#!/bin/bash
# The main job, for now: iris-render on the built-in laser-wakefield-like example.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
out=${1:-wake.png}
build/apps/iris-render --example wake --dims 96 192 96 --scene examples/wake.json --out "$out" --timings
echo "wrote $out"
