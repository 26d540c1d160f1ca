#!/bin/bash
# Faults on loopback, with the real server, iris-sim under mpirun and clients (crowd.py, iris-client):
#   server-restart   the server is killed (SIGKILL) mid-run and started again on the same ports: the
#                    simulation goes on while it is away, reconnects, brings its steering state back,
#                    the new server streams its frames again, and after a clean stop every step is in
#                    its diagnostics (a row for each) and the run is listed as finished.
#   rank-killed      one rank of one of two simulations is killed: the server lists that one as lost,
#                    tells its viewer (Closed), and goes on serving the other one.
#   client-vanishes  clients reset or close their connection while a large frame (a requested PNG, or
#                    a stream frame) is being written to them: the server, a steady viewer, a steering
#                    client and the simulation carry on, and the server gives back their connections.
#   faults.sh BUILD_DIR WORK_DIR FAULT
set -euo pipefail
build=$1
work=$2
fault=$3
here=$(cd "$(dirname "$0")" && pwd)
source "$here/server.sh"
fail() {
  echo "FAIL ($fault): $*"
  echo "--- server log"; tail -20 "$work/server.log" || true
  for log in "$work"/sim-*.log; do [ -f "$log" ] && { echo "--- $log"; tail -10 "$log"; }; done
  exit 1
}
# run_sim NAME RANKS STEPS WIDTH HEIGHT [ARGS]: iris-sim in the background (sets sim_pid),
# diagnostics every step.
run_sim() {
  local name=$1 ranks=$2 steps=$3 width=$4 height=$5
  shift 5
  mkdir -p "$work/out-$name"
  mpirun --oversubscribe -np "$ranks" "$build/apps/iris-sim" --scenario "${scenario:-lwfa}" -d 1 "$ranks" 1 -g 16 64 16 -s "$steps" \
    --output "$work/out-$name" --diag "$work/diag-$name.csv" --diag.period 1 --insitu.period 1 \
    --insitu.serverport "$sim_port" --insitu.tokenfile "$sim_token_file" --insitu.name "$name" --insitu.imagewidth "$width" --insitu.imageheight "$height" \
    "$@" > "$work/sim-$name.log" 2>&1 &
  sim_pid=$!
  pids+=($sim_pid)
}
state_of() { client list 2> /dev/null | awk -v n="$1" '$1 == n {print $5}'; }
in_state() { [ "$(state_of "$1")" = "$2" ]; }
wait_state() { wait_for "$patience" in_state "$1" "$2"; }  # NAME STATE
steps_done() { echo $(( $(wc -l < "$work/diag-$1.csv") - 2 )); }
stop_sim() {  # MPIRUN_PID: a clean stop, as Ctrl-C
  kill -TERM $(pgrep -P "$1") 2> /dev/null || true
  wait "$1" || fail "the simulation did not stop cleanly"
}
watch() {  # NAME SECONDS [ARGS]: a well-behaved viewer in the background (sets watch_pid)
  local name=$1 seconds=$2
  shift 2
  rm -f "$work/watch-$name.log"  # an earlier viewer's 'first frame' must not pass for this one's
  python3 "$here/crowd.py" watch 127.0.0.1 "$http_port" "$name" "$work/watch-$name.json" "$seconds" "$@" \
    > "$work/watch-$name.log" 2>&1 &
  watch_pid=$!
  pids+=($watch_pid)
  wait_for "$patience" grep -q 'first frame' "$work/watch-$name.log" || fail "the viewer of $name got no frame"
}
report() { python3 -c "import json, sys; print(json.load(open(sys.argv[1]))$2)" "$work/watch-$1.json"; }
longest_gap() { report "$1" '["segments"]' | python3 -c "import ast, sys; print(max([g for _, g, _ in ast.literal_eval(sys.stdin.read())] or [99]))"; }
# NAME: its viewer kept getting frames: no gap over its limit, the larger of 5 s and 4 of the
# simulation's steps as measured from the viewer's own frames (crowd.py: a sanitizer or a loaded
# machine makes steps longer; a viewer the server stalls gets nothing until a TCP timeout, minutes).
check_steady() {
  local gap limit
  gap=$(longest_gap "$1")
  limit=$(report "$1" '["gap_limit"]')
  awk "BEGIN {exit !($gap <= $limit)}" || fail "the viewer of $1 went $gap s without a frame (limit $limit s)"
  echo "$1: $(report "$1" '["frames"]') frames, longest gap $gap s (limit $limit s, a step $(report "$1" '["step_seconds"]') s)"
}

start_server "$build" "$work" fault-token
case "$fault" in
server-restart)
  # A run without end, stopped cleanly (as Ctrl-C) once the new server streams it: how fast the
  # machine steps decides nothing (a fixed step count could end before the reconnection).
  run_sim restart 4 1000000 160 120
  mpirun_pid=$sim_pid
  wait_state restart running || fail "the simulation never appeared in the server's list"
  client --sim restart send BackgroundColor 0.3 0.6 0.9 > /dev/null || fail "steering failed before the restart"
  watch restart 60
  first_watch=$watch_pid
  reached() { [ "$(steps_done restart)" -ge "$1" ]; }
  wait_for "$patience" reached 30 || fail "the simulation did not get to step 30"
  kill -KILL "$server_pid"
  wait "$server_pid" 2> /dev/null || true
  at_kill=$(steps_done restart)
  sleep 2  # the server stays away a while (not a bound)
  wait_for "$patience" reached $((at_kill + 1)) || fail "the simulation stopped stepping while the server was away (at step $at_kill)"
  while_away=$(steps_done restart)
  launch_server "$sim_port" "$http_port"
  wait_state restart running || fail "the simulation did not reconnect to the restarted server (at step $(steps_done restart))"
  at_reconnect=$(steps_done restart)
  wait "$first_watch" || true
  watch restart 120
  # The new server streams: the viewer's first frame is in. Some more steps, then the clean stop.
  wait_for "$patience" reached $((at_reconnect + 10)) || fail "the simulation stopped stepping after the reconnection"
  stop_sim "$mpirun_pid"
  wait "$watch_pid" || true
  steps=$(steps_done restart)
  # Every step is in the diagnostics, once and in order.
  python3 - "$work/diag-restart.csv" "$steps" << 'EOF' || fail "the diagnostics are incomplete"
import sys
rows = [line.split(",")[0] for line in open(sys.argv[1]).read().splitlines()[1:]]
want = [str(s) for s in range(int(sys.argv[2]) + 1)]
if rows != want:
    missing = sorted(set(want) - set(rows), key=int)[:10]
    raise SystemExit(f"{len(rows)} rows for {len(want)} steps; missing {missing}")
EOF
  after=$(report restart '["first_step"]')
  [ "$after" != None ] && [ "$after" -ge "$at_kill" ] || fail "the restarted server streamed no new frames (first step $after, killed at $at_kill)"
  report restart '["backgrounds"]' | grep -q '0.3, 0.6, 0.9' || fail "the steering state did not come back with the reconnection: $(report restart '["backgrounds"]')"
  [ "$(report restart '["closed"]')" != "[]" ] || fail "the viewer of the restarted server was not told that the run ended"
  wait_state restart finished || fail "the restarted server does not list the run as finished: $(client list)"
  echo "PASS: killed at step $at_kill, stepped on to $while_away while away, reconnected by step $at_reconnect, all $steps steps in the diagnostics, frames from step $after on from the new server"
  ;;
rank-killed)
  run_sim steady 2 100000 160 120
  steady_pid=$sim_pid
  run_sim doomed 4 100000 160 120
  doomed_pid=$sim_pid
  wait_state steady running && wait_state doomed running || fail "the simulations never appeared: $(client list)"
  watch doomed 60
  doomed_watch=$watch_pid
  watch steady 12
  steady_watch=$watch_pid
  victim=
  for p in $(pgrep -P "$doomed_pid"); do
    tr '\0' '\n' < /proc/$p/environ | grep -qx 'OMPI_COMM_WORLD_RANK=2' && victim=$p
  done
  [ -n "$victim" ] || fail "no rank 2 among the processes of mpirun $doomed_pid"
  sleep 1  # the viewers watch a while first (pacing, not a bound)
  kill -KILL "$victim"
  killed_at=$(date +%s.%N)
  wait "$doomed_pid" && fail "mpirun reported success after a rank was killed"
  wait_state doomed lost || fail "the server does not list the simulation as lost: $(client list)"
  wait "$doomed_watch" || true
  told=$(report doomed '["closed"]')
  [ "$told" != "[]" ] || fail "the viewer of the killed simulation was not told (Closed): $(cat "$work/watch-doomed.log")"
  # The other simulation is still served: it steps on, its viewer kept getting frames, a new one gets one.
  step_of() { client list | awk -v n="$1" '$1 == n {print $4}'; }
  before=$(step_of steady)
  steps_on() { [ "$(step_of steady)" -gt "$before" ]; }
  wait_for "$patience" steps_on || fail "the other simulation is not served (at step $before, $(state_of steady))"
  after=$(step_of steady)
  [ "$(state_of steady)" = running ] || fail "the other simulation is not listed as running: $(client list)"
  client --sim steady save --frames 2 --out "$work/steady-frames" > /dev/null || fail "no frames of the other simulation after the kill"
  client --sim steady send BackgroundColor 0.1 0.2 0.3 > /dev/null || fail "the other simulation cannot be steered after the kill"
  wait "$steady_watch" || true
  check_steady steady
  stop_sim "$steady_pid"
  wait_state steady finished || fail "the other simulation is not listed as finished after its clean stop: $(client list)"
  echo "PASS: rank 2 of 4 killed; listed as lost and its viewer told: $told; the other simulation stepped $before -> $after and was served"
  ;;
client-vanishes)
  # The current density of a thermal plasma, opaque: noise, a PNG that compresses badly, far larger
  # than a socket's buffers.
  echo '{"step": 2, "sources": [{"name": "J_magnitude", "transfer_function": {"colormap": "viridis", "opacity": 0.6}}]}' > "$work/noisy.json"
  scenario=thermal run_sim big 2 100000 640 480 --insitu.scene "$work/noisy.json"
  big_pid=$sim_pid
  wait_state big running || fail "the simulation never appeared"
  files_before=$(ls /proc/$server_pid/fd | wc -l)
  watch big 12
  steady_watch=$watch_pid
  python3 "$here/crowd.py" vanish 127.0.0.1 "$http_port" big 30 > "$work/vanish.log" 2>&1 &
  vanish_pid=$!
  pids+=($vanish_pid)
  python3 "$here/bad_viewer.py" 127.0.0.1 "$http_port" big flap 8 > "$work/flap.log" 2>&1 &
  flap_pid=$!
  pids+=($flap_pid)
  for i in $(seq 5); do
    client --sim big send Weighting "0.$i" > /dev/null || fail "a steering message failed while clients vanished"
    sleep 1  # steering spread over the vanishing (pacing, not a bound)
  done
  wait "$vanish_pid" || fail "the vanishing client failed: $(tail -3 "$work/vanish.log")"
  size=$(sed -n 's/.*frame of \([0-9]*\) bytes.*/\1/p' "$work/vanish.log")
  [ "${size:-0}" -ge 100000 ] || fail "the requested frames ($size bytes) are too small to be cut in the middle of a write"
  wait "$flap_pid" || fail "the flapping client failed: $(tail -3 "$work/flap.log")"
  kill -0 "$server_pid" || fail "the server died"
  [ "$(state_of big)" = running ] || fail "the simulation is no longer served"
  client --sim big save --frames 1 --out "$work/after" > /dev/null || fail "no frame after the vanishing clients"
  wait "$steady_watch" || true
  check_steady big
  files_back() { [ "$(ls /proc/$server_pid/fd | wc -l)" -le "$files_before" ]; }
  wait_for "$patience" files_back || true
  files=$(ls /proc/$server_pid/fd | wc -l)
  [ "$files" -le "$files_before" ] || fail "the server holds $files files, $files_before before the clients came"
  stop_sim "$big_pid"
  wait_state big finished || fail "the run is not listed as finished: $(client list)"
  echo "PASS: $(tail -1 "$work/vanish.log"); $(grep -c 'opened and dropped' "$work/flap.log") stream frames cut; the server, a steady viewer and steering carried on"
  ;;
*)
  fail "unknown fault $fault (server-restart, rank-killed, client-vanishes)"
  ;;
esac
