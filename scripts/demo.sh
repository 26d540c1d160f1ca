#!/bin/bash
# The main job: iris-server, a small laser-wakefield simulation over several MPI ranks with the
# visualization plugin, and the URL to open. Ctrl-C stops everything.
#   scripts/demo.sh                         # GPU if there is one, else an interactive CPU size
#   IRIS_HTTP_PORT=8080 IRIS_SIM_PORT=8100 IRIS_RANKS=4 scripts/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh

http_port=${IRIS_HTTP_PORT:-8080}
sim_port=${IRIS_SIM_PORT:-8100}
token=${IRIS_TOKEN:-$(od -An -N12 -tx1 /dev/urandom | tr -d ' \n')}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
if command -v nvidia-smi > /dev/null && nvidia-smi -L > /dev/null 2>&1 && build/apps/iris-sim --help 2>&1 | grep -q cuda; then
  ranks=${IRIS_RANKS:-2}; backend=cuda
else
  ranks=${IRIS_RANKS:-4}; backend=cpu
  export OMP_NUM_THREADS=1  # the ranks share the cores
fi
read -r -a sim_args <<< "$(scripts/demo-args.sh "$backend" "$ranks")"

pids=()
stop() {
  trap - INT TERM EXIT
  echo "stopping"
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
}
trap stop INT TERM EXIT

output=${IRIS_OUTPUT:-demo-output}
mkdir -p "$output"  # the simulation's secret (made by the server, mode 0600) is kept beside its output
build/apps/iris-server --sim-port "$sim_port" --http-port "$http_port" --token "$token" --sim-token-file "$output/sim-token" &
pids+=($!)
sleep 0.5
mpirun --oversubscribe --bind-to none -np "$ranks" build/apps/iris-sim "${sim_args[@]}" -s 1000000 \
  --progress 10 --output "$output" --insitu.serverport "$sim_port" --insitu.tokenfile "$output/sim-token" --insitu.name lwfa &
pids+=($!)
echo
echo "Iris is running: open http://127.0.0.1:$http_port/?token=$token  (Ctrl-C stops)"
echo
wait -n "${pids[@]}"
