// iris-bench strong (under mpirun): the thesis's table 7.3, strong scaling of one frame.
#pragma once

#include "core/vec.h"
#include "exec/device.h"

namespace iris {

// Every rank renders its brick of a fixed `grid` (the wake volume, J and E, the filling view) at
// width x height and the bricks are composited in visibility order (on the device with `resident`);
// prints, on rank 0, the slowest rank's ray casting, the compositing and the whole frame (median,
// min, max over `repeats` frames after 3 warm-up frames) and writes a "strong" record.
int strong_benchmark(Backend backend, Int3 grid, int width, int height, int repeats, bool resident);

// The bricks of `ranks` over `grid`: each prime factor of `ranks` (largest first) splits the axis
// whose bricks are longest, so that bricks stay near cubes.
Int3 near_cubic_split(Int3 grid, int ranks);

}  // namespace iris
