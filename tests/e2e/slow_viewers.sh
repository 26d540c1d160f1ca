#!/bin/bash
# A slow client and a vanishing client do not slow the simulation: two runs of the same simulation
# (iris-sim under mpirun -np 2 with a frame every step) at the same time, one with three stalled
# WebSocket viewers and one that connects, reads part of a frame and vanishes, over and over, the
# other with none, take about as long; and the server still serves a well-behaved viewer afterwards,
# its memory bounded.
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
  mkdir -p "$work/out-$1"
  mpirun --oversubscribe -np 2 "$build/apps/iris-sim" --scenario lwfa -d 1 2 1 -g 16 64 16 -s "$steps" \
    --output "$work/out-$1" --insitu.period 1 --insitu.serverport "$sim_port" --insitu.tokenfile "$sim_token_file" --insitu.name "$1" \
    --insitu.imagewidth 160 --insitu.imageheight 120 > "$work/$1.log" 2>&1 || fail "simulation $1 failed"
  end=$(date +%s.%N)
  awk "BEGIN {print $end - $start}"
}
steps=60

# The bad viewers subscribe to the noisy run as soon as it is listed.
(
  for _ in $(seq 600); do client list 2> /dev/null | grep -q '^noisy ' && break; sleep 0.1; done
  for _ in 1 2 3; do python3 "$here/bad_viewer.py" 127.0.0.1 "$http_port" noisy stall 120 & done
  python3 "$here/bad_viewer.py" 127.0.0.1 "$http_port" noisy flap 120 &
  wait
) > "$work/viewers.log" 2>&1 &
pids+=($!)
# Both runs at once: whatever else loads the machine (other tests, a CPU hog) falls on both alike,
# so the run without viewers is the baseline of the same moment.
run_sim quiet > "$work/quiet.seconds" &
quiet_pid=$!
pids+=($quiet_pid)
noisy=$(run_sim noisy)
wait "$quiet_pid" || fail "simulation quiet failed"
baseline=$(cat "$work/quiet.seconds")
[ "$(grep -c 'reading nothing' "$work/viewers.log")" = 3 ] || fail "the stalled viewers never got in: $(head -5 "$work/viewers.log")"
grep -q 'opened and dropped' "$work/viewers.log" || fail "the vanishing viewer did not run"
echo "simulation: $baseline s without viewers, $noisy s with 3 stalled and 1 vanishing viewer, at the same time"
# A ratio, generous: the two runs share the cores unevenly at times (the one that ends first leaves
# them to the other), and a simulation that waited on viewers that never read would wait until they
# leave (120 s), many times over.
awk "BEGIN {exit !($noisy <= 2 * $baseline)}" || fail "the bad viewers slowed the simulation ($baseline s -> $noisy s)"

# The server still serves, and its memory stayed bounded while the viewers stalled.
rss_kb=$(awk '/VmRSS/ {print $2}' /proc/$server_pid/status)
echo "server resident memory: $rss_kb kB"
[ "$rss_kb" -lt 400000 ] || fail "the server holds $rss_kb kB"
grep -q 'quiet' <(client list) || fail "the server no longer lists the finished run"
echo "PASS"
