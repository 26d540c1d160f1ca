#!/bin/bash
# A slow client and a vanishing client do not slow the simulation: the same run (iris-sim under
# mpirun -np 2 with a frame every step) takes about as long with three stalled WebSocket viewers and
# one that connects, reads part of a frame and vanishes, over and over, as with none; and the server
# still serves a well-behaved viewer afterwards, its memory bounded.
#   slow_viewers.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
here=$(cd "$(dirname "$0")" && pwd)
source "$here/server.sh"
fail() {
  echo "FAIL: $*"
  tail -20 "$work/server.log" || true
  exit 1
}
start_server "$build" "$work" t
run_sim() {  # name -> seconds the run took
  local start end
  start=$(date +%s.%N)
  mpirun --oversubscribe -np 2 "$build/apps/iris-sim" --scenario lwfa -d 1 2 1 -g 16 64 16 -s "$steps" \
    --output "$work" --insitu.period 1 --insitu.serverport "$sim_port" --insitu.tokenfile "$sim_token_file" --insitu.name "$1" \
    --insitu.imagewidth 160 --insitu.imageheight 120 > "$work/$1.log" 2>&1 || fail "simulation $1 failed"
  end=$(date +%s.%N)
  awk "BEGIN {print $end - $start}"
}
steps=60
baseline=$(run_sim quiet)

# The same run with bad viewers: they subscribe as soon as the simulation is listed.
(
  for _ in $(seq 600); do client list 2> /dev/null | grep -q '^noisy ' && break; sleep 0.1; done
  for _ in 1 2 3; do python3 "$here/bad_viewer.py" 127.0.0.1 "$http_port" noisy stall 120 & done
  python3 "$here/bad_viewer.py" 127.0.0.1 "$http_port" noisy flap 120 &
  wait
) > "$work/viewers.log" 2>&1 &
pids+=($!)
noisy=$(run_sim noisy)
[ "$(grep -c 'reading nothing' "$work/viewers.log")" = 3 ] || fail "the stalled viewers never got in: $(head -5 "$work/viewers.log")"
grep -q 'opened and dropped' "$work/viewers.log" || fail "the vanishing viewer did not run"
echo "simulation: $baseline s without viewers, $noisy s with 3 stalled and 1 vanishing viewer"
awk "BEGIN {exit !($noisy < 1.5 * $baseline + 3)}" || fail "the bad viewers slowed the simulation ($baseline s -> $noisy s)"

# The server still serves, and its memory stayed bounded while the viewers stalled.
rss_kb=$(awk '/VmRSS/ {print $2}' /proc/$server_pid/status)
echo "server resident memory: $rss_kb kB"
[ "$rss_kb" -lt 400000 ] || fail "the server holds $rss_kb kB"
grep -q 'quiet' <(client list) || fail "the server no longer lists the finished run"
echo "PASS"
