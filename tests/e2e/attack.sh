#!/bin/bash
# The attacks of issue 15 against the real parts on loopback: iris-server (with its UDP list),
# iris-sim under mpirun -np 2 with the visualization plugin, honest clients (iris-client, a crowd.py
# viewer) and attacker.py, every attack bounded in count and time:
#   1. 1000 fake introductions on the simulation port from 200 addresses (no secret, a wrong one, the
#      honest run's name, a header claiming 60 MiB): none accepted, no name taken, the run listed;
#   2. 2000 idle connections, half-sent requests and ping-answering watchers from one address: the
#      server keeps at most its per-address share (and probation), while iris-client lists, steers
#      and a viewer gets frames;
#   3. everything at once for 15 s (attacker.py all) beside an honest viewer and iris-client;
#   4. afterwards the server gives back every connection the attacks held;
#   5. out of file descriptors: a second server started under `prlimit --nofile=200` clamps its
#      limits and says so; with its soft limit then lowered at run time below what it holds, a flood
#      of connections makes accept fail (EMFILE): it must back off, not spin, and serve again once
#      descriptors are back.
#   attack.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
here=$(cd "$(dirname "$0")" && pwd)
source "$here/server.sh"
fail() {
  echo "FAIL: $*"
  echo "--- server log"; tail -20 "$work/server.log" || true
  echo "--- simulation log"; tail -10 "$work/sim.log" || true
  exit 1
}
server_args=(--infoport 0)
start_server "$build" "$work" attack-token
info_port=$(awk '/^infoport/ {print $2}' "$work/server.log")
mkdir -p "$work/output"
mpirun --oversubscribe -np 2 "$build/apps/iris-sim" --scenario lwfa -d 1 2 1 -g 16 32 16 -s 1000000 --output "$work/output" \
  --insitu.period 1 --insitu.serverport "$sim_port" --insitu.tokenfile "$sim_token_file" --insitu.name honest \
  --insitu.imagewidth 96 --insitu.imageheight 64 > "$work/sim.log" 2>&1 &
sim_pid=$!
pids+=($sim_pid)
for _ in $(seq 300); do client list 2> /dev/null | grep -q '^honest .*running' && break; sleep 0.2; done
client list | grep -q '^honest .*running' || fail "the honest simulation never appeared in the list"
files_before=$(ls /proc/$server_pid/fd | wc -l)
# iris-client as anyone would run it: no token, from 127.0.0.1 (the attacker is 127.0.5.1).
anyone() { "$build/apps/iris-client" --server "$server" "$@"; }
honest_clients() {  # SECONDS: list, steer and watch while an attack runs
  python3 "$here/crowd.py" watch 127.0.0.1 "$http_port" honest "$work/watch-$2.json" "$1" > "$work/watch-$2.log" 2>&1 &
  local watcher=$!
  local end=$((SECONDS + $1 - 1)) lists=0 steered=0
  while [ $SECONDS -lt $end ]; do
    anyone list | grep -q '^honest .*running' && lists=$((lists + 1)) || fail "iris-client list failed during the attack ($2)"
    client --sim honest send Weighting 0.5 | grep -q '^ack' && steered=$((steered + 1)) || fail "steering failed during the attack ($2)"
    sleep 0.5
  done
  wait "$watcher" || true
  python3 - "$work/watch-$2.json" "$2" "$lists" "$steered" << 'EOF' || fail "the honest viewer was not served during the attack ($2)"
import json, sys
r = json.load(open(sys.argv[1]))
gap = max([g for _, g, _ in r["segments"]] or [99])
print(f"{sys.argv[2]}: the honest viewer got {r['frames']} frames (longest gap {gap} s); {sys.argv[3]} lists and {sys.argv[4]} steering messages went through")
sys.exit(0 if r["frames"] > 0 and gap <= 5 and not r["problems"] else 1)
EOF
}

# 1. Fake introductions. The server's log says what it refused, at most 5 lines a second after 20.
lines_before=$(wc -l < "$work/server.log")
start=$SECONDS
python3 "$here/attacker.py" introductions 127.0.0.1 "$sim_port" 1000 honest || fail "a fake introduction was accepted"
lines=$(( $(wc -l < "$work/server.log") - lines_before ))
echo "the server logged $lines lines about 1000 fake introductions in $((SECONDS - start)) s"
[ "$lines" -le $((25 + 5 * (SECONDS - start + 1))) ] || fail "the server logged $lines lines about 1000 fake introductions"
[ "$(client list | wc -l)" = 1 ] || fail "a fake simulation is listed: $(client list)"
client list | grep -q '^honest .*running' || fail "the honest run is gone after the fake introductions"

# 2. Places held from one address.
python3 "$here/attacker.py" hold 127.0.0.1 "$http_port" honest 2000 14 > "$work/hold.log" 2>&1 &
holder=$!
pids+=($holder)
# What the server holds: its open files, sampled (the attacker's own count lags behind the server's).
(most=0; while kill -0 "$holder" 2> /dev/null; do n=$(ls /proc/$server_pid/fd | wc -l); [ "$n" -gt "$most" ] && most=$n; echo "$most" > "$work/hold.files"; sleep 0.1; done) &
pids+=($!)
sleep 3
honest_clients 8 hold
wait "$holder" || fail "the holding attacker failed: $(cat "$work/hold.log")"
cat "$work/hold.log"
held=$(( $(cat "$work/hold.files") - files_before ))
echo "the server held at most $held more files than before the attack"
# The address's share (64), the connections on probation (64) and the honest clients (a few) at
# most, out of 2000 tried at once.
[ "$held" -le 140 ] || fail "one address made the server hold $held connections at once"

# 3. Everything at once.
python3 "$here/attacker.py" all 127.0.0.1 "$http_port" "$sim_port" "$info_port" honest 15 "$work/attack.json" --rate 150 \
  > "$work/attack.log" 2>&1 &
attacker=$!
pids+=($attacker)
sleep 1
honest_clients 13 all
wait "$attacker" || fail "violations: $(cat "$work/attack.log")"
cat "$work/attack.log"
[ "$(client list | wc -l)" = 1 ] || fail "a fake simulation is listed: $(client list)"

# 4. Everything given back (the request deadline is 10 s; watchers were closed by the attacker).
for _ in $(seq 150); do [ "$(ls /proc/$server_pid/fd | wc -l)" -le "$files_before" ] && break; sleep 0.1; done
files_after=$(ls /proc/$server_pid/fd | wc -l)
[ "$files_after" -le "$files_before" ] || fail "the server holds $files_after files after the attacks, $files_before before"
echo "the server holds $files_after files after the attacks, $files_before before"

# 5. Out of descriptors.
prlimit --nofile=200:200 "$build/apps/iris-server" --sim-port 0 --http-port 0 --token attack-token > "$work/small.log" 2>&1 &
small=$!
pids+=($small)
for _ in $(seq 100); do grep -q '^http-port' "$work/small.log" && break; sleep 0.1; done
small_http=$(awk '/^http-port/ {print $2}' "$work/small.log")
grep '^limits' "$work/small.log"
read -r sims https < <(awk '/^limits/ {print $3, $5}' "$work/small.log")
[ $((sims + https)) -le 200 ] || fail "limits of $sims simulations and $https HTTP connections under a descriptor limit of 200"
grep -q 'clamped to the descriptor limit of 200' "$work/small.log" || fail "the server did not say it clamped its limits"
prlimit --pid "$small" --nofile=24:200
python3 "$here/attacker.py" flood 127.0.0.1 "$small_http" 100 6 > "$work/flood.log" 2>&1 &
flooder=$!
pids+=($flooder)
sleep 1.5
ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
t0=$(ticks "$small")
sleep 3
t1=$(ticks "$small")
hz=$(getconf CLK_TCK)
cpu=$(awk "BEGIN {print ($t1 - $t0) / $hz}")
echo "out of descriptors: the server used $cpu s of CPU in 3 s of failing accepts"
# A relative bound, with its reason: an accept loop that fails and tries again at once keeps a core
# busy (3 s of CPU in 3 s); one that backs off uses next to nothing. 0.3 s leaves room for a loaded machine.
awk "BEGIN {exit !($cpu < 0.3)}" || fail "the accept loop spins while out of descriptors ($cpu s of CPU in 3 s)"
grep -q 'cannot accept' "$work/small.log" || fail "the server never ran out of descriptors (the test did not test)"
prlimit --pid "$small" --nofile=200:200
wait "$flooder" || true
ok=0
for _ in $(seq 100); do
  "$build/apps/iris-client" --server "http://127.0.0.1:$small_http" list > /dev/null 2>&1 && ok=1 && break
  sleep 0.2
done
[ "$ok" = 1 ] || fail "the server did not serve again once it had descriptors"
echo "PASS: fake introductions, places held from one address, everything at once, descriptors"
