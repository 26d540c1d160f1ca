// Benchmark drivers behind iris-bench.
#pragma once

#include <string>

#include "exec/device.h"

namespace iris {

// Prints one row per workload: median, min and max ms per frame of the ray casting kernel, lattice
// samples per second and texels per second. `which`: 7.1, 7.2, target, all or smoke; `quick`: the
// same tables at tiny sizes. Each row is also a "render" record (bench/results.h).
int render_benchmark(Backend backend, const std::string& which, int repeats, const std::string& sampling,
                     bool compare_options, bool quick = false);

}  // namespace iris
