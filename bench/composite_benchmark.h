// iris-bench composite: run under mpirun; see composite_benchmark.cpp.
#pragma once

#include <utility>
#include <vector>

#include "exec/device.h"

namespace iris {

// Times each compositing strategy for RGBA float images of `sizes` (default 1024^2, 1600x1200,
// 1920x1080 and 4096^2) and prints, on rank 0, ms per frame and bytes sent per rank against
// 2(1-1/p)*W*H*16; each row is also a "composite" record (bench/results.h).
// With `resident`, the images lie in `backend` memory and the GPU-resident compositor blends them there.
// With `finished`, the display rank gathers the finished 8-bit frame (composite_rgb8).
int composite_benchmark(int repeats, bool dense, bool half, bool resident, bool finished, Backend backend,
                        const std::vector<std::pair<int, int>>& sizes = {});

}  // namespace iris
