#!/bin/bash
# The demo's simulation, one place for scripts/demo.sh and the browser test (tests/web): prints the
# iris-sim arguments and the frame size for a backend, as shell words.
#   scripts/demo-args.sh cpu|cuda RANKS
# cpu: the lwfa scenario at its defaults (32 x 256 x 32 cells, 8 x 12.8 x 8 um: the pulse's peak
# enters the plasma after about 90 steps and a wake of 2-3 plasma wavelengths follows it), one
# particle per cell (a cold plasma on the lattice), a frame every 6th step at 480 x 360: on two
# cores the pulse and the first wake period show within 30 s (docs/SIMULATION.md).
# cuda: the same physics at 128 x 1024 x 128 cells of 0.125 x 0.05 x 0.125 um (16 x 51 x 16 um), a
# frame every step at 1024 x 768.
set -euo pipefail
backend=${1:?usage: demo-args.sh cpu|cuda RANKS}
ranks=${2:?usage: demo-args.sh cpu|cuda RANKS}
case "$backend" in
  cpu) echo "--scenario lwfa -d 1 $ranks 1 -m --ppc 1 --backend cpu --insitu.period 6 --insitu.imagewidth 480 --insitu.imageheight 360" ;;
  cuda) echo "--scenario lwfa -d 1 $ranks 1 -m -g 128 1024 128 --cell 0.125e-6 0.05e-6 0.125e-6 --backend cuda --insitu.period 1 --insitu.imagewidth 1024 --insitu.imageheight 768" ;;
  *) echo "demo-args.sh: backend '$backend': expected cpu or cuda" >&2; exit 2 ;;
esac
