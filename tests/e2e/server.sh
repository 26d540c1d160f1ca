# Sourced by the end-to-end tests: a fresh WORK folder, cleanup of every started process, and
# iris-server on free loopback ports. Sets server, sim_port, http_port, server_pid and client()
# (steering with TOKEN). `server_prefix` (an array, e.g. (taskset -c 1)) runs the server under a
# command; `launch_server SIM_PORT HTTP_PORT` starts it again on given ports (a restart). The
# simulation secret is in $sim_token_file (the same across restarts): iris-sim --insitu.tokenfile.
#   start_server BUILD WORK TOKEN
# How long a test waits for something that must happen (the server's ports, a simulation in the
# list, a state, a frame) before it calls that a failure: a cut-off that turns a hang into a
# failure, not a speed bound. A passing run never waits it out; everything waited for comes within
# seconds even under a sanitizer beside a CPU hog, so only what never comes reaches it.
patience=60
# wait_for SECONDS COMMAND...: COMMAND every 0.1 s until it succeeds (status 0), or 1 once SECONDS
# of wall time have passed (counted by the clock, so a slow COMMAND does not stretch the wait).
wait_for() {
  local end=$((SECONDS + $1))
  shift
  until "$@"; do
    [ "$SECONDS" -lt "$end" ] || return 1
    sleep 0.1
  done
}
pids=()
server_prefix=()
server_args=()  # more flags for iris-server
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
}
trap cleanup EXIT
launch_server() {
  local log=$server_work/server.log
  # The old log goes first: its port lines must not pass for the new server's.
  if [ -f "$log" ]; then cat "$log" >> "$server_work/server.log.old" && rm -f "$log"; fi
  sim_token_file=$server_work/sim-token
  "${server_prefix[@]}" "$server_build/apps/iris-server" --sim-port "$1" --http-port "$2" --token "$client_token" \
    --sim-token-file "$sim_token_file" ${server_args[@]+"${server_args[@]}"} > "$log" 2>&1 &
  server_pid=$!
  pids+=($server_pid)
  wait_for "$patience" grep -q '^http-port' "$log" || true
  sim_port=$(awk '/^sim-port/ {print $2}' "$log")
  http_port=$(awk '/^http-port/ {print $2}' "$log")
  [ -n "$sim_port" ] && [ -n "$http_port" ] || { echo "FAIL: the server printed no ports"; cat "$log"; exit 1; }
  server=http://127.0.0.1:$http_port
}
start_server() {
  server_build=$1 server_work=$2 client_token=$3
  rm -rf "$server_work"
  mkdir -p "$server_work"
  launch_server 0 0
}
client() { "$server_build/apps/iris-client" --server "$server" --token "$client_token" "$@"; }
