// iris-bench composite: run under mpirun; see composite_benchmark.cpp.
#pragma once

namespace iris {

// Times each compositing strategy for 1024^2, 1600x1200, 1920x1080 and 4096^2 RGBA float images and
// prints, on rank 0, ms per frame and bytes sent per rank against 2(1-1/p)*W*H*16.
int composite_benchmark(int repeats, bool dense, bool half);

}  // namespace iris
