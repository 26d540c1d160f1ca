#!/bin/bash
# The evaluation of the thesis's chapter 7, rerun on this machine, with its report:
#   scripts/bench-all.sh [--quick] [--only PARTS] [--fresh] [--build DIR] [--gpus G] [--deadline EPOCH] OUTDIR
# writes OUTDIR/parts/PART.jsonl (one JSON object per measured row, each part opened by a "meta"
# record naming the card, date and commit), OUTDIR/results.jsonl (all parts), OUTDIR/logs/ and,
# through bench/report.py, OUTDIR/PERFORMANCE-report.md with its SVG figures.
#
# PARTS (comma-separated; default all, in this order):
#   ceilings  the machine's own limits (memory, PCIe, loopback, MPI bandwidth; GPU clocks, SMs)
#   7.1 7.2   render time against image size and against grid size (iris-bench render)
#   target    1920x1080 of 256x1024x256 and its options (preview, register caps, skipping)
#   7.3       strong scaling: 256x512x128 at 1024^2 over 1, 2, 4, 8 ranks sharing the device
#   7.4       compositing against ranks (2, 4, 8, 16) and image size, resident and host paths
#   pic       the simulation's ns per particle-step (KHI-like, LWFA-like)
#   latency   command-to-image latency at 512^2 and 1024^2: iris-client against a paused iris-sim
#             through a real iris-server on loopback; at 1920x1080 also the frames per second under
#             a continuous orbit (iris-client fps, into logs/fps-1920x1080.log)
#   insitu    the plugin's cost against the simulation's step time (a 1024^2 frame every step)
#   weak      the whole loop (simulation + a frame every step) at 1, 2, 4, 8, 16 ranks, one brick each
# Resumable: a part whose file exists is kept unless --only names it (or --fresh clears all); a
# part that fails or runs past its time limit leaves an "error" record and the others go on.
# --quick: every part at tiny sizes on the CPU (CI proves the command with it in well under 90 s).
# --build DIR: where the binaries are (default build/; scripts/gpu.sh passes .gpu/build).
# --gpus G: the ranks of every mpirun take one of G GPUs each (scripts/gpu-per-rank.sh); default:
# all share device 0.
# --deadline EPOCH (seconds since 1970): no command runs past it; a part it cuts short is not
# kept, no part starts with less than IRIS_BENCH_MIN_SECONDS (60) left, and both kinds are measured
# by the next run (exit status 3), so that a call with a time limit (the GPU machine's 600 s)
# still returns what it finished.
# The full run takes more than one 600 s device call on one H100 with 16 cores (c07704f: ceilings
# to pic in 467 s; latency, insitu and weak come on top). The report is rewritten after every
# part; alone, from the records:
#   python3 bench/report.py OUTDIR/results.jsonl OUTDIR
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
usage() {
  echo "usage: scripts/bench-all.sh [--quick] [--only PARTS] [--fresh] [--build DIR] [--gpus G] [--deadline EPOCH] OUTDIR" >&2
  echo "  PARTS: comma-separated of: ceilings 7.1 7.2 target 7.3 7.4 pic latency insitu weak" >&2
  exit 2
}
all_parts="ceilings 7.1 7.2 target 7.3 7.4 pic latency insitu weak"
quick=0 fresh=0 only="" build=$here/build out="" gpus=1 deadline=""
while [ $# -gt 0 ]; do
  case "$1" in
  --quick) quick=1 ;;
  --fresh) fresh=1 ;;
  --only) [ $# -ge 2 ] || usage; only=${2//,/ }; shift ;;
  --build) [ $# -ge 2 ] || usage; build=$2; shift ;;
  --gpus) [ $# -ge 2 ] || usage; gpus=$2; shift
    case "$gpus" in ''|*[!0-9]*|0) echo "bench-all.sh: --gpus: '$gpus' is not a positive integer" >&2; exit 2 ;; esac ;;
  --deadline) [ $# -ge 2 ] || usage; deadline=$2; shift
    case "$deadline" in ''|*[!0-9]*) echo "bench-all.sh: --deadline: '$deadline' is not a time in seconds since 1970" >&2; exit 2 ;; esac ;;
  -h|--help) sed -n '2,/^set -uo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
  -*) echo "bench-all.sh: unknown option '$1'" >&2; usage ;;
  *) [ -z "$out" ] || { echo "bench-all.sh: one OUTDIR only ('$out', then '$1')" >&2; usage; }; out=$1 ;;
  esac
  shift
done
[ -n "$out" ] || { echo "bench-all.sh: OUTDIR is required" >&2; usage; }
for p in $only; do
  case " $all_parts " in *" $p "*) ;; *) echo "bench-all.sh: unknown part '$p' (expected: $all_parts)" >&2; exit 2 ;; esac
done
for tool in iris-bench iris-sim iris-server iris-client; do
  [ -x "$build/apps/$tool" ] || { echo "bench-all.sh: $build/apps/$tool is missing (build first, or give --build DIR)" >&2; exit 2; }
done
command -v mpirun > /dev/null || { echo "bench-all.sh: mpirun is not on PATH" >&2; exit 2; }
command -v python3 > /dev/null || { echo "bench-all.sh: python3 is not on PATH" >&2; exit 2; }
mkdir -p "$out/parts" "$out/logs" || exit 2
out=$(cd "$out" && pwd)
[ "$fresh" = 1 ] && rm -f "$out"/parts/*.jsonl

bench=$build/apps/iris-bench
record() { python3 "$here/bench/record.py" "$@"; }
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
# --bind-to none: rank 0's encoder thread needs a core besides the simulation's (src/insitu/encoder.h).
mpi=(mpirun --oversubscribe --bind-to none)
# What every rank runs through: nothing, or the wrapper that gives it a GPU of its own.
rank=()
[ "$gpus" -gt 1 ] && rank=("$here/scripts/gpu-per-rank.sh" "$gpus")
if [ "$quick" = 1 ]; then
  backend=(--backend cpu)
  # Ranks that wait yield the core (4 ranks on CI's 2 cores), one thread each.
  export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1} OMPI_MCA_mpi_yield_when_idle=${OMPI_MCA_mpi_yield_when_idle:-1}
  card="CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
else
  backend=()
  if command -v nvidia-smi > /dev/null && nvidia-smi -L > /dev/null 2>&1; then
    # Named, not left to each tool's default: iris-sim runs on the CPU unless told (the plugin
    # renders where the fields are), iris-bench on the GPU when there is one.
    backend=(--backend cuda)
    card=$(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)
    clocks=$(nvidia-smi --query-gpu=driver_version,clocks.max.sm --format=csv,noheader | head -1)
  else
    card="CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
  fi
fi
# The commit the binaries were built from: gpu.sh build leaves it beside them (the device's copy
# of the tree may lack .git or be another checkout); else this tree's HEAD.
if [ -f "$build/commit.txt" ]; then commit=$(cat "$build/commit.txt")
else commit=$(git -C "$here" describe --always --dirty 2> /dev/null || echo unknown); fi

# One limit per command, so that a hung part cannot take the whole run (the device allows 600 s),
# and none past the --deadline.
capped() {
  local seconds=$1 left
  if [ -n "$deadline" ]; then
    left=$((deadline - $(date +%s)))
    [ "$left" -lt "$seconds" ] && seconds=$((left > 1 ? left : 1))
  fi
  echo "$seconds"
}
past_deadline() { [ -n "$deadline" ] && [ "$(date +%s)" -ge "$deadline" ]; }
limited() {
  local seconds
  past_deadline && return 124  # as if it had run out of time
  seconds=$(capped "$1")
  shift
  timeout --signal=TERM --kill-after=10 "$seconds" "$@"
}

# The server for the parts that stream frames; ports and the token in the part's log folder.
server_pid=""
start_server() {
  sim_token_file=$out/logs/$1-sim-token
  "$build/apps/iris-server" --sim-port 0 --http-port 0 --token bench --sim-token-file "$sim_token_file" > "$out/logs/$1-server.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do grep -q '^http-port' "$out/logs/$1-server.log" && break; sleep 0.1; done
  sim_port=$(awk '/^sim-port/ {print $2}' "$out/logs/$1-server.log")
  http_port=$(awk '/^http-port/ {print $2}' "$out/logs/$1-server.log")
  [ -n "$sim_port" ] && [ -n "$http_port" ] || { echo "iris-server printed no ports"; return 1; }
}
stop_server() {
  if [ -n "$server_pid" ]; then kill "$server_pid" 2> /dev/null; wait "$server_pid" 2> /dev/null; fi
  server_pid=""
}
client() { "$build/apps/iris-client" --server "http://127.0.0.1:$http_port" --token bench "$@"; }
# The command line of iris-sim's LWFA under mpirun, streaming to the part's server, stopped after
# SECONDS at most, into the array sim (an array, not a function, so that "${sim[@]}" & gives the
# process itself in $!):   sim_command SECONDS RANKS GRID_X GRID_Y GRID_Z W H
sim_command() {
  sim=(timeout --signal=TERM --kill-after=10 "$(capped "$1")" "${mpi[@]}" -np "$2" "${rank[@]}" "$build/apps/iris-sim"
       --scenario lwfa -d 1 "$2" 1 -g "$3" "$4" "$5" "${backend[@]}" --progress 1000 --insitu.serverport "$sim_port"
       --insitu.tokenfile "$sim_token_file"
       --insitu.imagewidth "$6" --insitu.imageheight "$7")
}

# Sizes: the thesis's (and the GPU's) for a full run, tiny ones for --quick.
if [ "$quick" = 1 ]; then
  repeat=3 composite_repeat=3 strong_ranks="1 2 4" composite_ranks="2 4" weak_ranks="1 2 4"
  strong_args=(--grid 32 64 16 --image 128 128) composite_sizes=96x96,160x120
  sim_grid=(32 64 32) latency_sizes="64x64 128x128" latency_count=5 insitu_image=(128 128) insitu_steps=12 warm_steps=2
  weak_brick=(16 64 16) weak_image=(64 64) weak_steps=8 pic_set=smoke
else
  repeat=20 composite_repeat=10 strong_ranks="1 2 4 8" composite_ranks="2 4 8 16" weak_ranks="1 2 4 8 16"
  strong_args=() composite_sizes=1024x1024,1600x1200,1920x1080
  # The thesis's interactivity test: LWFA on 256x1024x256, here on one rank holding the device (the
  # production layout: one rank per GPU; the thesis spread this grid over 64 GPUs).
  read -r -a sim_grid <<< "${IRIS_BENCH_SIM_GRID:-256 1024 256}"
  latency_sizes="512x512 1024x1024 1920x1080" latency_count=50 insitu_image=(1024 1024)
  insitu_steps=70 warm_steps=10
  # Weak scaling: one 128^3 brick per rank, the ranks along y (the laser axis).
  weak_brick=(128 128 128) weak_image=(1024 1024) weak_steps=40 pic_set=all
fi
quick_flag=()
[ "$quick" = 1 ] && quick_flag=(--quick)

part_ceilings() {
  limited 120 "${mpi[@]}" -np 2 "${rank[@]}" "$bench" ceilings "${backend[@]}" "${quick_flag[@]}" --json "$1"
}
render_set() {  # render_set SET FILE ARGS...
  local set=$1 file=$2
  shift 2
  limited 240 "$bench" render --set "$set" --repeat "$repeat" "${backend[@]}" "${quick_flag[@]}" --json "$file" "$@"
}
part_7.1() { render_set 7.1 "$1"; }
part_7.2() { render_set 7.2 "$1"; }
part_target() { render_set target "$1" --options-too; }
part_7.3() {
  local p
  for p in $strong_ranks; do
    limited 120 "${mpi[@]}" -np "$p" "${rank[@]}" "$bench" strong "${strong_args[@]}" --repeat "$repeat" "${backend[@]}" --json "$1" || return
  done
}
part_7.4() {
  local p where
  for p in $composite_ranks; do
    for where in --resident "--resident --finished" ""; do
      limited 150 "${mpi[@]}" -np "$p" "${rank[@]}" "$bench" composite --sizes "$composite_sizes" --repeat "$composite_repeat" \
        $where "${backend[@]}" --json "$1" || return
    done
  done
}
part_pic() { limited 240 "$bench" pic --set "$pic_set" --repeat "$repeat" "${backend[@]}" --json "$1"; }
part_latency() {
  local size w h name simpid line status=0
  start_server latency || return
  for size in $latency_sizes; do
    w=${size%x*} h=${size#*x} name=latency$size
    sim_command 300 1 "${sim_grid[@]}" "$w" "$h"
    "${sim[@]}" -s 1000000 --insitu.period 1 --insitu.name "$name" > "$out/logs/latency-$size-sim.log" 2>&1 &
    simpid=$!
    for _ in $(seq 600); do
      client list 2> /dev/null | grep -q "^$name .* running" && break
      past_deadline && { kill "$simpid" 2> /dev/null; return 124; }
      sleep 0.2
    done
    client --sim "$name" send SimPause > /dev/null
    line=$(limited 120 "$build/apps/iris-client" --server "http://127.0.0.1:$http_port" --token bench --sim "$name" latency --count "$latency_count")
    echo "$size: $line"
    if [ "$size" = 1920x1080 ]; then  # frames/s under a continuous orbit: previews, then full-size frames
      for how in "" --fixed; do
        fps=$(limited 60 "$build/apps/iris-client" --server "http://127.0.0.1:$http_port" --token bench \
          --sim "$name" fps --seconds 10 $how --json 2>&1)
        echo "$fps" | grep -v '^{' | sed "s/^/$size paused: /" | tee -a "$out/logs/fps-$size.log"
        record fps --json "$(echo "$fps" | grep '^{' | tail -1)" --set image="[$w,$h]" ranks=1 \
          grid="[${sim_grid[0]},${sim_grid[1]},${sim_grid[2]}]" >> "$1" || status=1
      done
    fi
    kill "$simpid" 2> /dev/null
    wait "$simpid" 2> /dev/null
    record latency --line "$line" --log "$out/logs/latency-$size-sim.log" --set image="[$w,$h]" ranks=1 \
      grid="[${sim_grid[0]},${sim_grid[1]},${sim_grid[2]}]" count="$latency_count" >> "$1" || status=1
  done
  stop_server
  return $status
}
part_insitu() {
  local period status=0
  start_server insitu || return
  for period in 0 1; do
    sim_command 200 1 "${sim_grid[@]}" "${insitu_image[@]}"
    "${sim[@]}" -s "$insitu_steps" --insitu.period "$period" \
      --insitu.name "insitu$period" --step-times "$out/logs/insitu-period-$period.csv" > "$out/logs/insitu-period-$period-sim.log" 2>&1 ||
      { status=1; break; }
    record steps "$out/logs/insitu-period-$period.csv" --skip "$warm_steps" --part insitu \
      --log "$out/logs/insitu-period-$period-sim.log" --set period="$period" ranks=1 \
      grid="[${sim_grid[0]},${sim_grid[1]},${sim_grid[2]}]" image="[${insitu_image[0]},${insitu_image[1]}]" >> "$1" || status=1
  done
  stop_server
  return $status
}
part_weak() {
  local p status=0
  start_server weak || return
  for p in $weak_ranks; do
    sim_command 150 "$p" "${weak_brick[0]}" $((weak_brick[1] * p)) "${weak_brick[2]}" "${weak_image[@]}"
    # Plasma from the first cell, so that every rank's brick holds the same particles.
    "${sim[@]}" -s "$weak_steps" --plasma.start 0 --plasma.ramp 0 \
      --insitu.period 1 --insitu.name "weak$p" --step-times "$out/logs/weak-$p.csv" > "$out/logs/weak-$p-sim.log" 2>&1 ||
      { status=1; break; }
    record steps "$out/logs/weak-$p.csv" --skip "$warm_steps" --part weak --log "$out/logs/weak-$p-sim.log" \
      --set ranks="$p" brick="[${weak_brick[0]},${weak_brick[1]},${weak_brick[2]}]" \
      grid="[${weak_brick[0]},$((weak_brick[1] * p)),${weak_brick[2]}]" image="[${weak_image[0]},${weak_image[1]}]" >> "$1" || status=1
  done
  stop_server
  return $status
}

run_part() {
  local part=$1 file=$out/parts/$1.jsonl tmp=$out/parts/$1.jsonl.partial start status
  start=$(date +%s)
  echo "== $part"
  record meta "$part" --set card="$card" commit="$commit" quick="$([ "$quick" = 1 ] && echo true || echo false)" \
    host="$(uname -n)" cpu="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')" \
    cores="$(getconf _NPROCESSORS_ONLN)" gpus="$gpus" gpu_clocks="${clocks:-}" > "$tmp"
  "part_$part" "$tmp" > "$out/logs/$part.log" 2>&1
  status=$?
  stop_server
  tail -n 40 "$out/logs/$part.log" | grep -v '^{' | head -40
  if [ $status -ne 0 ] && [ -n "$deadline" ] && [ "$(date +%s)" -ge $((deadline - 1)) ]; then
    echo "== $part: cut short by the --deadline; not kept, the next run measures it"
    rm -f "$tmp"
    return 3
  fi
  if [ $status -ne 0 ]; then
    local why="exit status $status"
    [ $status = 124 ] || [ $status = 137 ] && why="ran past its time limit"
    record error "$part" "$why (logs/$part.log)" >> "$tmp"
    echo "== $part: FAILED ($why); see $out/logs/$part.log"
  fi
  record finish "$part" --seconds $(($(date +%s) - start)) >> "$tmp"
  mv "$tmp" "$file"
  return $status
}

# Nothing started here outlives the script.
write_report() {
  for part in $all_parts; do [ -f "$out/parts/$part.jsonl" ] && cat "$out/parts/$part.jsonl"; done > "$out/results.jsonl"
  python3 "$here/bench/report.py" "$out/results.jsonl" "$out"
}

trap 'stop_server; for job in $(jobs -p); do kill "$job" 2> /dev/null; done' EXIT
failed="" left=""
for part in $all_parts; do
  if [ -n "$only" ]; then
    case " $only " in *" $part "*) ;; *) continue ;; esac
  elif [ -f "$out/parts/$part.jsonl" ]; then
    echo "== $part: kept from an earlier run (name it in --only to measure it again)"
    continue
  fi
  if [ -n "$deadline" ] && [ $((deadline - $(date +%s))) -lt "${IRIS_BENCH_MIN_SECONDS:-60}" ]; then
    echo "== $part: not started, under ${IRIS_BENCH_MIN_SECONDS:-60} s before the --deadline; the next run measures it"
    left="$left $part"
    continue
  fi
  run_part "$part"
  case $? in 0) ;; 3) left="$left $part" ;; *) failed="$failed $part" ;; esac
  # After every part, so that a run cut short still leaves its report of what it measured.
  write_report > /dev/null 2>&1
done
write_report || exit 1
echo "report: $out/PERFORMANCE-report.md"
[ -z "$failed" ] || { echo "failed parts:$failed" >&2; exit 1; }
[ -z "$left" ] || { echo "parts left for the next run (the --deadline):$left" >&2; exit 3; }
