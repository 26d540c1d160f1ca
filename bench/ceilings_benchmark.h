// iris-bench ceilings: the machine's own limits that the report's analysis compares against.
#pragma once

#include "exec/device.h"

namespace iris {

// Writes one "ceilings" record: the device (multiprocessors, clocks, bus width), measured memory
// copy bandwidth on the device and on the host, pinned host<->device copies (CUDA), one TCP stream
// over loopback and, under mpirun with 2 or more ranks, MPI bandwidth between ranks 0 and 1.
// `quick`: small transfers. Needs MPI.
int ceilings_benchmark(Backend backend, bool quick);

}  // namespace iris
