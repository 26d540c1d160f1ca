// iris-bench pic: the simulation's throughput (docs/PERFORMANCE.md).
#pragma once

#include <string>

#include "exec/device.h"

namespace iris {

// Prints one row per load: ns per particle and step of the particle phase (gather, push,
// Esirkepov deposit, current guard exchange, migration), cells per second of the field solver,
// ms per step. `which`: khi, lwfa, all (GPU-filling sizes) or smoke (tiny, for CI). Needs MPI.
int pic_benchmark(Backend backend, const std::string& which, int steps);

}  // namespace iris
