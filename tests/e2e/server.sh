# Sourced by the end-to-end tests: a fresh WORK folder, cleanup of every started process, and
# iris-server on free loopback ports. Sets server, sim_port, http_port and client() (steering with TOKEN).
#   start_server BUILD WORK TOKEN
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
}
trap cleanup EXIT
start_server() {
  local build=$1 work=$2 token=$3
  rm -rf "$work"
  mkdir -p "$work"
  "$build/apps/iris-server" --sim-port 0 --http-port 0 --token "$token" > "$work/server.log" 2>&1 &
  server_pid=$!
  pids+=($server_pid)
  for _ in $(seq 100); do grep -q '^http-port' "$work/server.log" && break; sleep 0.1; done
  sim_port=$(awk '/^sim-port/ {print $2}' "$work/server.log")
  http_port=$(awk '/^http-port/ {print $2}' "$work/server.log")
  [ -n "$sim_port" ] && [ -n "$http_port" ] || { echo "FAIL: the server printed no ports"; exit 1; }
  server=http://127.0.0.1:$http_port
  client_token=$token
}
client() { "$build/apps/iris-client" --server "$server" --token "$client_token" "$@"; }
