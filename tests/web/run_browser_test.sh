#!/bin/bash
# ctest's browser test: starts a real iris-server and the demo's CPU simulation with the visualization
# plugin (under mpirun), then drives the browser client in headless Chromium (browser_test.mjs).
#
#   run_browser_test.sh IRIS_SERVER IRIS_SIM MPIEXEC ARTIFACT_DIR
#
# Exit 77 (ctest: skipped) without node or Chromium. Installs web/'s test dependency (npm ci) when
# web/node_modules is missing. Screenshots, the test's log and the server's and simulation's output
# stay in ARTIFACT_DIR. IRIS_SIM_RANKS (default 2), IRIS_SERVER_ARGS and IRIS_SIM_ARGS add to the
# defaults below.
set -euo pipefail
if [ $# -ne 4 ]; then
  echo "usage: $0 IRIS_SERVER IRIS_SIM MPIEXEC ARTIFACT_DIR" >&2
  exit 2
fi
server_bin=$1 sim_bin=$2 mpiexec=$3 artifacts=$4
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
chromium=${CHROMIUM:-/usr/bin/chromium}

command -v node > /dev/null || { echo "browser test skipped: node is not installed"; exit 77; }
[ -x "$chromium" ] || { echo "browser test skipped: no Chromium at $chromium"; exit 77; }
if [ ! -d "$root/web/node_modules/playwright-core" ]; then
  command -v npm > /dev/null || { echo "browser test skipped: npm is not installed"; exit 77; }
  echo "installing web/'s test dependency (npm ci)"
  (cd "$root/web" && npm ci --no-audit --no-fund)
fi

mkdir -p "$artifacts"
rm -f "$artifacts"/*.png "$artifacts"/log.txt

answers() { python3 -c 'import sys, urllib.request; urllib.request.urlopen(sys.argv[1], timeout=2).read()' "$1" > /dev/null 2>&1; }
token=browser-test-$$-$RANDOM
name=browser-test-$$

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null || true
  done
}
trap cleanup EXIT

# Ports 0: the server picks free ones and prints them ("sim-port P", "http-port P").
# shellcheck disable=SC2086  # the extra arguments are meant to split
"$server_bin" --sim-port 0 --http-port 0 --token "$token" --sim-token-file "$artifacts/sim-token" --web "$root/web" ${IRIS_SERVER_ARGS:-} \
  > "$artifacts/server.log" 2>&1 &
pids+=($!)
sim_port="" http_port=""
for _ in $(seq 100); do
  sim_port=$(awk '$1 == "sim-port" { print $2 }' "$artifacts/server.log")
  http_port=$(awk '$1 == "http-port" { print $2 }' "$artifacts/server.log")
  [ -n "$sim_port" ] && [ -n "$http_port" ] && break
  kill -0 "${pids[0]}" 2> /dev/null || { echo "iris-server exited:"; cat "$artifacts/server.log"; exit 1; }
  sleep 0.1
done
[ -n "$http_port" ] || { echo "iris-server printed no ports:"; cat "$artifacts/server.log"; exit 1; }
url=http://127.0.0.1:$http_port
answers "$url/api/simulations" || { echo "iris-server does not answer on $url"; cat "$artifacts/server.log"; exit 1; }

ranks=${IRIS_SIM_RANKS:-2}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1} OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
  OMPI_MCA_btl=self,vader OMPI_MCA_rmaps_base_oversubscribe=1
# The demo's wakefield (scripts/demo-args.sh, the CPU variant): ranks along y, the laser's axis.
mkdir -p "$artifacts/sim-output"
read -r -a demo_args <<< "$("$root/scripts/demo-args.sh" cpu "$ranks")"
# shellcheck disable=SC2086
"$mpiexec" --oversubscribe -np "$ranks" "$sim_bin" "${demo_args[@]}" -s 1000000 \
  --output "$artifacts/sim-output" --insitu.serverip 127.0.0.1 --insitu.serverport "$sim_port" --insitu.tokenfile "$artifacts/sim-token" \
  --insitu.name "$name" ${IRIS_SIM_ARGS:-} > "$artifacts/sim.log" 2>&1 &
pids+=($!)

status=0
IRIS_URL=$url IRIS_SIM=$name IRIS_TOKEN=$token IRIS_ARTIFACTS=$artifacts CHROMIUM=$chromium \
  node "$here/browser_test.mjs" || status=$?
if [ "$status" -ne 0 ]; then
  echo "--- server log (tail) ---"; tail -n 40 "$artifacts/server.log" || true
  echo "--- simulation log (tail) ---"; tail -n 40 "$artifacts/sim.log" || true
fi
# The scene document the browser downloaded is one iris-render reads: rendered offline over small
# volumes of its sources' names (zeros: the point is that the document is accepted whole).
render_bin=$(dirname "$server_bin")/iris-render
if [ "$status" -eq 0 ] && [ -x "$render_bin" ] && [ -f "$artifacts/scene.json" ]; then
  head -c $((4 * 8 * 8 * 8)) /dev/zero > "$artifacts/zeros.raw"
  sources=$(python3 -c "import json, sys; print(' '.join(s['name'] for s in json.load(open(sys.argv[1]))['sources']))" "$artifacts/scene.json")
  volumes=()
  for s in $sources; do volumes+=(--volume "$s=$artifacts/zeros.raw"); done
  if "$render_bin" "${volumes[@]}" --dims 8 8 8 --scene "$artifacts/scene.json" --out "$artifacts/scene-offline.png" \
      --backend cpu > "$artifacts/render.log" 2>&1; then
    echo "ok: iris-render --scene reads the downloaded scene document ($sources)"
  else
    echo "FAIL: iris-render refused the downloaded scene document:"; cat "$artifacts/render.log"; status=1
  fi
  rm -f "$artifacts/zeros.raw"
fi
exit "$status"
