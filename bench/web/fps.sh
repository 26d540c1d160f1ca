#!/bin/bash
# The browser's frame rate at 1920x1080 on this machine: starts iris-server and a small simulation on
# the CPU (one rank, 1920x1080 frames), waits until its fields have something to show, then runs
# bench/web/fps.mjs (headless Chromium, viewport 1920x1080) and prints its line.
#
#   bench/web/fps.sh [BUILD_DIR]        (default build; needs apps/iris-server and apps/iris-sim)
#
# FPS_SECONDS    orbiting time (default 10)
# FPS_SCENARIO   lwfa (default: 32x64x32 cells, moving window, the laser pulse) or weibel (32^3, the
#                filaments of the instability: busier images, larger JPEGs)
# FPS_MODE       fixed (default: full-size frames while orbiting) or adaptive (the server's previews)
# FPS_SIM_THREADS  OpenMP threads of the simulation (default 1, so that the browser has a core)
# FPS_OUT        logs, a screenshot and result.json (default BUILD_DIR/bench-web-fps)
# On the CPU the simulation, not the browser, limits the frames shown; the line's "ceiling" is what
# the browser could show if they came faster (docs/PERFORMANCE.md).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=${FPS_OUT:-$build/bench-web-fps}
seconds=${FPS_SECONDS:-10}
mode=${FPS_MODE:-fixed}
case "$mode" in fixed) fixed=--fixed ;; adaptive) fixed= ;; *) echo "fps.sh: FPS_MODE must be fixed or adaptive" >&2; exit 2 ;; esac
for tool in iris-server iris-sim; do
  [ -x "$build/apps/$tool" ] || { echo "fps.sh: $build/apps/$tool is not built" >&2; exit 1; }
done
command -v node > /dev/null || { echo "fps.sh: node is not installed" >&2; exit 1; }
if [ ! -d "$root/web/node_modules/playwright-core" ]; then
  (cd "$root/web" && npm ci --no-audit --no-fund > /dev/null)
fi
mkdir -p "$out"

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
}
trap cleanup EXIT

token=fps-$$-$RANDOM
name=fps1080
"$build/apps/iris-server" --sim-port 0 --http-port 0 --token "$token" --sim-token-file "$out/sim-token" --web "$root/web" > "$out/server.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do grep -q '^url ' "$out/server.log" && break; sleep 0.1; done
sim_port=$(awk '$1 == "sim-port" {print $2}' "$out/server.log")
http_port=$(awk '$1 == "http-port" {print $2}' "$out/server.log")
[ -n "$http_port" ] || { echo "fps.sh: iris-server printed no ports" >&2; cat "$out/server.log" >&2; exit 1; }
url=http://127.0.0.1:$http_port

# No frames before the fields have something to show (lwfa: the pulse is in the box by step 300;
# weibel: filaments out of the noise), then one every 50th step while running, so the steps stay
# fast; once paused, every camera change renders.
case "${FPS_SCENARIO:-lwfa}" in
lwfa) scenario="--scenario lwfa -g 32 64 32 -m"; first=300 ;;
weibel) scenario="--scenario weibel -g 32 32 32"; first=100 ;;
*) echo "fps.sh: FPS_SCENARIO must be lwfa or weibel" >&2; exit 2 ;;
esac
# shellcheck disable=SC2086  # $scenario is several flags
OMP_NUM_THREADS=${FPS_SIM_THREADS:-1} "$build/apps/iris-sim" $scenario -s 1000000 --quiet \
  --output "$out/sim-output" --insitu.start "$first" --insitu.period 50 --insitu.serverport "$sim_port" --insitu.tokenfile "$out/sim-token" --insitu.name "$name" \
  --insitu.imagewidth 1920 --insitu.imageheight 1080 > "$out/sim.log" 2>&1 &
pids+=($!)
step=""
for _ in $(seq 1200); do
  step=$(python3 -c 'import json, sys, urllib.request
for s in json.load(urllib.request.urlopen(sys.argv[1] + "/api/simulations", timeout=2)):
    if s["name"] == sys.argv[2]: print(s["step"])' "$url" "$name" 2> /dev/null || true)
  [ -n "$step" ] && [ "$step" -ge "$first" ] && break
  kill -0 "${pids[1]}" 2> /dev/null || { echo "fps.sh: iris-sim exited" >&2; cat "$out/sim.log" >&2; exit 1; }
  sleep 0.2
done
[ -n "$step" ] && [ "$step" -ge "$first" ] || { echo "fps.sh: no frame of step $first within 4 minutes" >&2; exit 1; }

# shellcheck disable=SC2086  # $fixed is one flag or none
node "$root/bench/web/fps.mjs" --url "$url" --sim "$name" --token "$token" --seconds "$seconds" $fixed \
  --json --artifacts "$out" > "$out/result.txt"
head -1 "$out/result.txt"
tail -1 "$out/result.txt" > "$out/result.json"
