#!/bin/bash
# In situ end to end on loopback: iris-server, iris-sim under mpirun -np 4 with the visualization
# plugin, and iris-client as the viewer and the steering client. Checks that frames arrive, that
# steering changes them, that pause stops the time step and play resumes it, that a client without
# the token may not steer, that a refused message leaves everything running, and that every rank
# applied the same steering messages in the same order (the plugin's --insitu.trace).
#   insitu_e2e.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
source "$(dirname "$0")/server.sh"
server_log=$work/server.log
sim_log=$work/sim.log
fail() {
  echo "FAIL: $*"
  echo "--- server log"; tail -20 "$server_log" || true
  echo "--- simulation log"; tail -20 "$sim_log" || true
  exit 1
}
start_server "$build" "$work" e2e-token

mkdir -p "$work/trace" "$work/output"
mpirun --oversubscribe -np 4 "$build/apps/iris-sim" --scenario lwfa -d 1 4 1 -g 16 64 16 -s 100000 \
  --output "$work/output" --insitu.period 1 --insitu.serverport "$sim_port" --insitu.tokenfile "$sim_token_file" --insitu.name e2e \
  --insitu.imagewidth 160 --insitu.imageheight 120 --insitu.trace "$work/trace" > "$sim_log" 2>&1 &
pids+=($!)

listed() { client list 2> /dev/null | grep -q "^e2e .*${1:-}"; }
step_now() { client list | awk '/^e2e / {print $4}'; }

# The simulation appears in the list.
wait_for "$patience" listed || fail "the simulation never appeared in the server's list"
client list | grep '^e2e ' 

# Frames arrive; a camera move changes them.
client --sim e2e save --frames 2 --out "$work/before" || fail "no frames"
[ -f "$work/before/frame_00001.png" ] || fail "save wrote no PNG files"
client --sim e2e send SimPause
wait_for "$patience" listed paused || fail "the simulation did not report paused"
step1=$(step_now)
sleep 1.5  # a window in which the step must not move (a slow machine sees less, never a false failure)
step2=$(step_now)
[ "$step1" = "$step2" ] || fail "the time step moved while paused ($step1 -> $step2)"
client --sim e2e save --frames 1 --out "$work/paused_a"
client --sim e2e send CameraPosition 4e-6 9e-6 -3e-6
client --sim e2e send CameraFocalPoint 8e-7 3.2e-6 8e-7
client --sim e2e send BackgroundColor 0.2 0.1 0.3
client --sim e2e send Weighting 0.8
client --sim e2e send DataSourceB B_magnitude
client --sim e2e send CompositingModeMIP
client --sim e2e send Clipping 0 0 0 1 0.9 1
client --sim e2e send CompositingModeAlphaBlend
echo '{"sources": [{"transfer_function": {"colormap": "viridis", "opacity": 0.2}}]}' > "$work/scene.json"
client --sim e2e send SceneUpdate "$work/scene.json"
# A message the simulation refuses (no such field) is answered and changes nothing.
client --sim e2e send DataSourceA no_such_field || true
# Without the token a client may watch but not steer.
if "$build/apps/iris-client" --server "$server" --sim e2e send SimPlay 2> "$work/no_token.txt"; then
  fail "a client without the token was allowed to steer"
fi
# While paused nothing but steering changes the picture: once the steering is applied and rendered,
# the server's latest frame (the first one a new viewer gets) differs from the one before it.
changed_frame() {
  rm -rf "$work/paused_b"
  client --sim e2e save --frames 1 --out "$work/paused_b" > /dev/null &&
    ! cmp -s "$work/paused_a/frame_00000.png" "$work/paused_b/frame_00000.png"
}
wait_for "$patience" changed_frame || fail "steering did not change the frame"
client list | grep -q '^e2e .*paused' || fail "the unauthorised SimPlay was applied"

# Play resumes the time step.
client --sim e2e send SimPlay
advanced() { [ "$(step_now)" -gt "$step2" ]; }
wait_for "$patience" advanced || fail "the time step did not advance after SimPlay ($step2 -> $(step_now))"
step3=$(step_now)
client --sim e2e latency --count 3 || fail "latency measurement failed"

# Every rank applied the same messages in the same order: once the second SimPause is in rank 0's
# trace, the other ranks' traces come to be the same (they apply each message at the same step).
client --sim e2e send SimPause
wait_for "$patience" listed paused || fail "the simulation did not report paused"
traces_agree() {
  [ "$(grep -c ' SimPause ' "$work/trace/insitu-trace-0.txt")" -ge 2 ] || return 1
  for r in 1 2 3; do cmp -s "$work/trace/insitu-trace-$r.txt" "$work/trace/insitu-trace-0.txt" || return 1; done
}
if ! wait_for "$patience" traces_agree; then
  for r in 1 2 3; do diff "$work/trace/insitu-trace-0.txt" "$work/trace/insitu-trace-$r.txt" | head -5; done
  fail "the ranks applied other messages than rank 0"
fi
lines=$(wc -l < "$work/trace/insitu-trace-0.txt")
[ "$lines" -ge 12 ] || fail "rank 0 applied only $lines messages"
grep -q 'DataSourceA .* refused' "$work/trace/insitu-trace-0.txt" || fail "the bad DataSourceA was not refused"
grep -q 'SceneUpdate .* ok' "$work/trace/insitu-trace-0.txt" || fail "the SceneUpdate was not applied"
# The simulation and the server still serve after all of it.
client list | grep '^e2e ' || fail "the simulation is gone"
echo "PASS: frames, steering, pause/play, token, refusal, $lines messages in the same order on 4 ranks"
