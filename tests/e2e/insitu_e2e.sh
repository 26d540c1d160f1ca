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

# The simulation appears in the list.
for _ in $(seq 300); do client list 2> /dev/null | grep -q '^e2e ' && break; sleep 0.2; done
client list | grep '^e2e ' || fail "the simulation never appeared in the server's list"

# Frames arrive; a camera move changes them.
client --sim e2e save --frames 2 --out "$work/before" || fail "no frames"
[ -f "$work/before/frame_00001.png" ] || fail "save wrote no PNG files"
client --sim e2e send SimPause
for _ in $(seq 50); do client list | grep -q '^e2e .*paused' && break; sleep 0.1; done
client list | grep '^e2e .*paused' || fail "the simulation did not report paused"
step1=$(client list | awk '/^e2e / {print $4}')
sleep 1.5
step2=$(client list | awk '/^e2e / {print $4}')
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
# While paused nothing but steering changes the picture: after the last re-render the server's
# latest frame (the first one a new viewer gets) shows the final state.
sleep 2
client --sim e2e save --frames 1 --out "$work/paused_b"
cmp -s "$work/paused_a/frame_00000.png" "$work/paused_b/frame_00000.png" && fail "steering did not change the frame"
client list | grep -q '^e2e .*paused' || fail "the unauthorised SimPlay was applied"

# Play resumes the time step.
client --sim e2e send SimPlay
sleep 1.5
step3=$(client list | awk '/^e2e / {print $4}')
[ "$step3" -gt "$step2" ] || fail "the time step did not advance after SimPlay ($step2 -> $step3)"
client --sim e2e latency --count 3 || fail "latency measurement failed"

# Every rank applied the same messages in the same order.
sleep 0.5
client --sim e2e send SimPause
sleep 0.5
lines=$(wc -l < "$work/trace/insitu-trace-0.txt")
[ "$lines" -ge 12 ] || fail "rank 0 applied only $lines messages"
for r in 1 2 3; do
  head -n "$lines" "$work/trace/insitu-trace-$r.txt" | cmp -s - "$work/trace/insitu-trace-0.txt" ||
    fail "rank $r applied other messages than rank 0"
done
grep -q 'DataSourceA .* refused' "$work/trace/insitu-trace-0.txt" || fail "the bad DataSourceA was not refused"
grep -q 'SceneUpdate .* ok' "$work/trace/insitu-trace-0.txt" || fail "the SceneUpdate was not applied"
# The simulation and the server still serve after all of it.
client list | grep '^e2e ' || fail "the simulation is gone"
echo "PASS: frames, steering, pause/play, token, refusal, $lines messages in the same order on 4 ranks"
