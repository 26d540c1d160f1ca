#!/bin/bash
# Soak: iris-sim under mpirun -np 4 with the visualization plugin every step, one iris-server, and in
# loaded phases a crowd (crowd.py, one Python process): 32 WebSocket viewers and 2 steering clients
# that connect, read, stall and disconnect at random, a client sending malformed messages (WebSocket,
# HTTP and the simulation port), and an unauthorised client trying to steer. Quiet phases without
# any client come before, between and after the loaded ones, in the same run.
#
# Fails when: the step rate with clients is more than 10 % under the rate without, per second of wall
# time and per second of the ranks' CPU time alike (soak_monitor.py; measured twice when the first
# says so, and both must); the server's memory grows by more than 64 MiB over its size before the
# clients, or by more than 8 MiB from the first loaded phases to the last; a viewer that reads goes
# without a frame longer than the larger of 5 s and 4 of the simulation's steps (crowd.py), gets a
# malformed frame or a step that goes back; a malformed message is not answered as docs/PROTOCOL.md
# says; a steering message without the right token is applied (the
# steering state every viewer sees, and every rank's trace of applied messages); or, after the run
# ends, the server does not list it as finished, tell its viewer, close its connection and give back
# every file it held, or keeps its name from a new run.
#
# The simulation runs on half of the CPUs (the first, at least one) and the server and the clients on
# the others, as on a cluster, where the server has a node of its own: what is measured is whether the
# server's clients can slow the simulation through the link, not whether they share its cores. The
# other CPUs are kept busy in the quiet phases too, by a busy loop at the lowest priority that yields
# to the server and the clients: a busy neighbour slows the simulation's cores by itself (shared
# caches, a virtual machine's CPUs that are one core's hyperthreads, the scheduler moving other work
# over; 14 % measured here), the same in both phases then, so that the phases differ by the clients.
# With IRIS_SOAK_ATTACKER=1 (ctest soak_attack) every loaded phase is followed by a quiet one and an
# attacked one: the same honest clients with the same seed, and attacker.py beside them (every attack
# of issue 15, paced, from other loopback addresses than the honest clients'). Then it also fails when
# the step rate with the attacker, or the frames per second of 4 viewers that never stall, are more
# than 10 % under those with the honest clients alone. The attacker runs at nice 19, as the ballast
# does (IRIS_SOAK_ATTACKER_NICE): here it shares one CPU with the server and the honest clients, and
# what is measured is what the server lets it do, not how much CPU its own Python process takes from
# theirs (a remote attacker has machines of its own). Its attacks reach the same counts at nice 5,
# where its own process then slows the wall-clock step rate, not the rate per CPU second
# (docs/SECURITY.md has both runs).
#   soak.sh BUILD_DIR WORK_DIR
#   IRIS_SOAK_SECONDS (default 60): seconds with clients, in loaded phases of IRIS_SOAK_BLOCK seconds
#   (default 10), each between two quiet phases of IRIS_SOAK_QUIET seconds (default 5); by hand, e.g.
#   IRIS_SOAK_SECONDS=600 IRIS_SOAK_BLOCK=60 for ten minutes of load. IRIS_SOAK_SEED (default 1).
set -euo pipefail
build=$1
work=$2
here=$(cd "$(dirname "$0")" && pwd)
source "$here/server.sh"
seconds=${IRIS_SOAK_SECONDS:-60}
quiet=${IRIS_SOAK_QUIET:-5}
block_seconds=${IRIS_SOAK_BLOCK:-10}
seed=${IRIS_SOAK_SEED:-1}
attack=${IRIS_SOAK_ATTACKER:-0}
token=soak-token
fail() {
  echo "FAIL: $*"
  echo "--- server log"; tail -20 "$work/server.log" || true
  echo "--- simulation log"; tail -20 "$work/sim.log" || true
  exit 1
}

# CPUs: the simulation on the first half of those this process may use, everything else on the rest.
read -r sim_cpus other_cpus < <(python3 -c '
import os
c = sorted(os.sched_getaffinity(0))
h = max(1, len(c) // 2)
print(",".join(map(str, c[:h])), ",".join(map(str, c[h:] or c)))')
sim_pin=(taskset -c "$sim_cpus")
other_pin=(taskset -c "$other_cpus")
[ "$sim_cpus" = "$other_cpus" ] && echo "note: one CPU only; the simulation shares it with the clients"
echo "simulation on CPUs $sim_cpus; server and clients on $other_cpus; $seconds s with clients, seed $seed"

# The server's memory is measured: AddressSanitizer's quarantine of freed memory would read as growth.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}quarantine_size_mb=4"
server_prefix=("${other_pin[@]}")
ballast=()
[ "$attack" = 1 ] && server_args=(--infoport 0)
start_server "$build" "$work" "$token"
info_port=$(awk '/^infoport/ {print $2}' "$work/server.log")
files_before=$(ls /proc/$server_pid/fd | wc -l)
mkdir -p "$work/output" "$work/trace"
# A constant opacity: the cost of a frame does not depend on the fields (no empty space to skip), so
# that the step rate stays steady while the laser crosses the box, and quiet and loaded phases compare.
echo '{"sources": [{"transfer_function": {"colormap": "viridis", "opacity": 0.2}}]}' > "$work/scene.json"
"${sim_pin[@]}" mpirun --bind-to none --oversubscribe -np 4 "$build/apps/iris-sim" --scenario lwfa -d 1 4 1 -g 16 64 16 \
  -s 1000000 --output "$work/output" --diag "$work/diag.csv" --diag.period 1 --insitu.period 1 \
  --insitu.serverport "$sim_port" --insitu.tokenfile "$sim_token_file" --insitu.name soak --insitu.imagewidth 160 --insitu.imageheight 120 \
  --insitu.trace "$work/trace" --insitu.scene "$work/scene.json" > "$work/sim.log" 2>&1 &
sim_pid=$!
pids+=($sim_pid)
running() { client list 2> /dev/null | grep -q '^soak .*running'; }
wait_for "$patience" running || fail "the simulation never appeared in the server's list"
"${other_pin[@]}" python3 "$here/soak_monitor.py" watch "$work/diag.csv" "$server_pid" "$sim_pid" "$work/timeline.txt" &
pids+=($!)

if [ "$sim_cpus" != "$other_cpus" ]; then
  for c in ${other_cpus//,/ }; do
    nice -n 19 taskset -c "$c" python3 -c 'while True: pass' &
    pids+=($!)
    ballast+=($!)
  done
fi
# run_phases FILE COUNT FIRST: COUNT loaded phases of $block s, each between quiet ones, into FILE.
run_phases() {
  local b
  for b in $(seq "$3" $(($3 + $2 - 1))); do
    echo "$(date +%s.%N) quiet" >> "$1"
    sleep "$quiet"
    echo "$(date +%s.%N) loaded $work/crowd-$b.json" >> "$1"
    IRIS_SIM_PORT=$sim_port "${other_pin[@]}" python3 "$here/crowd.py" soak 127.0.0.1 "$http_port" soak "$token" \
      "$block" "$((seed * 100 + b))" "$work/crowd-$b.json" || failed=1
    kill -0 "$sim_pid" 2> /dev/null || fail "the simulation died under load"
    kill -0 "$server_pid" 2> /dev/null || fail "the server died under load"
    if [ "$attack" = 1 ]; then
      echo "$(date +%s.%N) quiet" >> "$1"
      sleep "$quiet"
      echo "$(date +%s.%N) attacked $work/crowd-$b-attacked.json" >> "$1"
      nice -n "${IRIS_SOAK_ATTACKER_NICE:-19}" "${other_pin[@]}" python3 "$here/attacker.py" all 127.0.0.1 "$http_port" "$sim_port" "$info_port" soak \
        "$block" "$work/attack-$b.json" > "$work/attack-$b.log" 2>&1 &
      local attacker=$!
      IRIS_SIM_PORT=$sim_port "${other_pin[@]}" python3 "$here/crowd.py" soak 127.0.0.1 "$http_port" soak "$token" \
        "$block" "$((seed * 100 + b))" "$work/crowd-$b-attacked.json" || failed=1
      wait "$attacker" || { cat "$work/attack-$b.log"; failed=1; }
      tail -1 "$work/attack-$b.log"
      kill -0 "$sim_pid" 2> /dev/null || fail "the simulation died under attack"
      kill -0 "$server_pid" 2> /dev/null || fail "the server died under attack"
    fi
  done
  echo "$(date +%s.%N) quiet" >> "$1"
  sleep "$quiet"
  echo "$(date +%s.%N) end" >> "$1"
}
blocks=$(( (seconds + block_seconds / 2) / block_seconds ))
[ "$blocks" -ge 2 ] || blocks=2
block=$(awk "BEGIN {print $seconds / $blocks}")
failed=0
run_phases "$work/phases.txt" "$blocks" 1
check=0
python3 "$here/soak_monitor.py" check "$work/timeline.txt" "$work/phases.txt" || check=$?
if [ "$check" = 2 ]; then
  # Only the step rate was off. Other work on the machine moves it too; a slowdown the clients cause
  # shows again in a second measurement, noise seldom does: the same again, once, decides.
  echo "soak: the step rate was off; measuring it once more"
  run_phases "$work/phases-2.txt" "$blocks" $((blocks + 1))
  check=0
  python3 "$here/soak_monitor.py" check "$work/timeline.txt" "$work/phases-2.txt" || check=$?
fi
touch "$work/timeline.txt.stop"
for p in "${ballast[@]}"; do kill "$p"; done
[ "$check" = 0 ] || failed=1
[ "$failed" = 0 ] || fail "violations under load (above)"

# The run ends while a viewer watches; the viewer stays connected afterwards, as a forgotten browser tab.
"${other_pin[@]}" python3 "$here/crowd.py" watch 127.0.0.1 "$http_port" soak "$work/watch.json" 60 --linger 4 > "$work/watch.log" 2>&1 &
watcher=$!
pids+=($watcher)
wait_for "$patience" grep -q 'first frame' "$work/watch.log" || fail "the final viewer got no frame"
# A clean stop (as Ctrl-C): every rank agrees on it at the next step and the plugin says goodbye.
kill -TERM $(pgrep -P "$sim_pid") 2> /dev/null || true
wait "$sim_pid" || fail "the simulation did not end cleanly (status $?)"
steps=$(( $(wc -l < "$work/diag.csv") - 2 ))
wait_for "$patience" grep -q 'Closed' "$work/watch.log" || fail "the viewer was not told that the run ended"
client list | grep -q '^soak .*finished' || fail "the server does not list the run as finished: $(client list)"
# While the viewer still holds its session: the simulation's connection is closed on the server's side.
sim_port_hex=$(printf '%04X' "$sim_port")
established() { awk -v p=":$sim_port_hex" '$2 ~ p"$" && $4 == "01"' /proc/net/tcp /proc/net/tcp6 2> /dev/null | wc -l; }
none_established() { [ "$(established)" = 0 ]; }
wait_for "$patience" none_established || fail "$(established) connections to the simulation port are still open after the run ended"
wait "$watcher" || true
files_back() { [ "$(ls /proc/$server_pid/fd | wc -l)" -le "$files_before" ]; }
wait_for "$patience" files_back || true
files_after=$(ls /proc/$server_pid/fd | wc -l)
[ "$files_after" -le "$files_before" ] || fail "the server holds $files_after files after the run, $files_before before it"
# Its name is free at once for a new run.
python3 "$here/crowd.py" claim 127.0.0.1 "$sim_port" soak "$sim_token_file" || fail "the finished run's name is still taken"
# No rank applied a message of the unauthorised client, and every rank applied the same ones.
python3 "$here/crowd.py" traces "$work/trace" 4 || fail "the ranks' traces show an unauthorised message"
rss_kb=$(awk '/VmRSS/ {print $2}' /proc/$server_pid/status)
echo "PASS: $steps steps, $blocks loaded phases of $block s, server at $rss_kb kB and $files_after files after the run"
