#!/bin/bash
# A run whose output folder goes away under it (a full or unmounted disk looks the same to it):
# iris-sim made the folder at start (it did not exist), the PNG writer a client turned on writes
# into it, then the folder is removed; the next write fails, the clients hear it as one Error
# message, and the simulation keeps stepping.
#   output_failure.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
here=$(cd "$(dirname "$0")" && pwd)
source "$here/server.sh"
fail() {
  echo "FAIL: $*"
  echo "--- simulation log"; tail -20 "$work/sim.log" || true
  exit 1
}
start_server "$build" "$work" output-token
out=$work/not/yet/there
"$build/apps/iris-sim" --scenario lwfa -g 16 64 16 -s 1000000 --ppc 1 --output "$out" --insitu.period 1 \
  --insitu.serverport "$sim_port" --insitu.tokenfile "$sim_token_file" --insitu.name out --insitu.imagewidth 64 --insitu.imageheight 48 > "$work/sim.log" 2>&1 &
pids+=($!)
# The patience for what never comes (a written cut-off, not a speed bound): 60 s.
for _ in $(seq 600); do client list 2> /dev/null | grep -q '^out ' && break; sleep 0.1; done
client list | grep -q '^out ' || fail "the simulation never appeared"
[ -d "$out" ] || fail "iris-sim did not make its output folder"
python3 "$here/watch_errors.py" 127.0.0.1 "$http_port" out "PNG writer: cannot write" 60 > "$work/watch.log" 2>&1 &
watcher=$!
pids+=($watcher)
for _ in $(seq 600); do grep -q subscribed "$work/watch.log" && break; sleep 0.1; done
client --sim out send PngWriterOn
for _ in $(seq 600); do compgen -G "$out/insitu_out_*.png" > /dev/null && break; sleep 0.1; done
compgen -G "$out/insitu_out_*.png" > /dev/null || fail "the PNG writer wrote nothing"
rm -rf "$work/not"
wait "$watcher" || fail "no Error reached the viewer: $(cat "$work/watch.log")"
grep "PNG writer" "$work/watch.log"
step1=$(client list | awk '/^out / {print $4}')
for _ in $(seq 600); do
  step2=$(client list | awk '/^out / {print $4}')
  [ "$step2" -gt "$step1" ] && break
  sleep 0.1
done
[ "$step2" -gt "$step1" ] || fail "the simulation stopped stepping after the failed write ($step1 -> $step2)"
echo "output failure: the folder was made at start, a failed PNG write reached the viewer as an Error, the run went on ($step1 -> $step2)"
