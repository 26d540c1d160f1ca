#!/bin/bash
# iris-server and iris-client from outside: ports printed, list, send, save, record, latency, fps,
# bad flags, and a clean stop on SIGTERM, with iris-sim (one rank, LWFA, a frame every step) as the
# simulation. Usage: cli_test.sh SERVER CLIENT IRIS_SIM
set -euo pipefail
server=$1 client=$2 sim=$3
work=$(mktemp -d)
server_pid="" sim_pid=""
cleanup() {
  [ -n "$sim_pid" ] && kill "$sim_pid" 2> /dev/null || true
  [ -n "$server_pid" ] && kill "$server_pid" 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
# What must come (the server's ports, the simulation in the list) is waited for up to 60 s of wall
# time: a cut-off for what never comes, not a speed bound.
wait_for() {  # SECONDS COMMAND...
  local end=$((SECONDS + $1))
  shift
  until "$@"; do
    [ "$SECONDS" -lt "$end" ] || return 1
    sleep 0.1
  done
}
listed() { "$client" --server "$url" list | grep -q '^clisim '; }

"$server" --help > "$work/help" && grep -q -- "--sim-port" "$work/help" || fail "server --help"
"$client" --help > "$work/help" && grep -q "latency" "$work/help" || fail "client --help"
if "$server" --bogus 2> "$work/err"; then fail "server accepted --bogus"; fi
[ "$(wc -l < "$work/err")" = 1 ] || fail "server bad flag: not one line"
if "$client" --server http://127.0.0.1:1 2> "$work/err"; then fail "client without command"; fi
[ "$(wc -l < "$work/err")" = 1 ] || fail "client bad flag: not one line"

"$server" --sim-port 0 --http-port 0 --token clitoken --sim-token-file "$work/sim-token" > "$work/out" 2> "$work/log" &
server_pid=$!
wait_for 60 grep -q '^url ' "$work/out" || true
sim_port=$(awk '$1 == "sim-port" {print $2}' "$work/out")
http_port=$(awk '$1 == "http-port" {print $2}' "$work/out")
grep -q '^token clitoken$' "$work/out" || fail "token line"
[ -n "$sim_port" ] && [ -n "$http_port" ] || fail "ports not printed"
url=http://127.0.0.1:$http_port

"$sim" --scenario lwfa -g 16 64 16 -s 1000000 --quiet --output "$work" --insitu.period 1 \
  --insitu.serverport "$sim_port" --insitu.tokenfile "$work/sim-token" --insitu.name clisim --insitu.imagewidth 96 --insitu.imageheight 64 &
sim_pid=$!
wait_for 60 listed || true
"$client" --server "$url" list | grep -q '^clisim 96x64 step [0-9]* running' || fail "list"

"$client" --server "$url" --token clitoken --sim clisim send CameraPosition 1 2 3 | grep -q '^ack [0-9]' || fail "send CameraPosition"
"$client" --server "$url" --token clitoken --sim clisim send TransferFunctionA 0 0 0 0 1 1 1 1 | grep -q '^ack' || fail "send table"
echo '{"background": [0.1, 0.2, 0.3], "mode": "mip"}' > "$work/scene.json"
"$client" --server "$url" --token clitoken --sim clisim send SceneUpdate "$work/scene.json" | grep -q '^ack' || fail "send SceneUpdate"
echo '{"sideways": true}' > "$work/bad.json"
if "$client" --server "$url" --token clitoken --sim clisim send SceneUpdate "$work/bad.json" 2> "$work/err"; then fail "bad scene accepted"; fi
grep -q "sideways" "$work/err" || fail "bad scene: no key named"
if "$client" --server "$url" --sim clisim send SimPause 2> "$work/err"; then fail "steered without the token"; fi
grep -q "token" "$work/err" || fail "no token message"

"$client" --server "$url" --sim clisim save --frames 3 --out "$work/frames" > /dev/null || fail "save"
[ "$(ls "$work/frames" | wc -l)" = 3 ] || fail "save: not 3 files"
head -c 8 "$work/frames/frame_00000.png" | od -c | grep -q 'P   N   G' || fail "save: not PNG"

"$client" --server "$url" --sim clisim record --seconds 1 --out "$work/video.mp4" > /dev/null || fail "record"
[ -s "$work/video.mp4" ] || fail "record: empty file"

"$client" --server "$url" --token clitoken --sim clisim latency --count 10 | grep -q '^latency over 10 commands: median' || fail "latency"

# fps while paused: camera commands at the default rate, frames counted over 2 one-second windows.
if "$client" --server "$url" --sim clisim fps 2> "$work/err"; then fail "fps without --seconds"; fi
[ "$(wc -l < "$work/err")" = 1 ] || fail "fps without --seconds: not one line"
"$client" --server "$url" --token clitoken --sim clisim send SimPause > /dev/null || fail "send SimPause"
"$client" --server "$url" --token clitoken --sim clisim fps --seconds 2 --json > "$work/fps" || fail "fps"
head -1 "$work/fps" | grep -Eq '^fps over 2 s: median [0-9.]+ frames/s \(min [0-9]+, max [0-9]+\); decode [0-9.]+ ms mean; [0-9]+ bytes mean per frame; [0-9]+x[0-9]+ frames of 96x64 jpeg q[0-9]+; [0-9]+ commands at 120 Hz; paused$' ||
  fail "fps report line: $(head -1 "$work/fps")"
awk 'NR == 1 { exit !($6 > 0) }' "$work/fps" || fail "fps: no frames per second ($(head -1 "$work/fps"))"
tail -1 "$work/fps" | grep -q '"fps_median":' || fail "fps --json"
"$client" --server "$url" --token clitoken --sim clisim fps --seconds 1 --rate 20 --fixed | grep -q ' 96x64 frames of 96x64 jpeg q85; [0-9]* commands at 20 Hz' ||
  fail "fps --fixed: not full-size frames"

kill -TERM "$server_pid"
wait "$server_pid" || fail "server exit status $?"
server_pid=""
grep -q "stopping" "$work/log" || fail "server did not say it stops"
# The simulation outlives its server (its link retries) and stops cleanly on SIGTERM; under a
# sanitizer a report anywhere in its life shows in this exit status.
kill -TERM "$sim_pid"
wait "$sim_pid" || fail "iris-sim exit status $?"
sim_pid=""
echo "cli ok"
