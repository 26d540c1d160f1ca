// The simulation's launch helper: parallel_for, except that small CPU loops (guard slabs, one
// laser plane, a few particles) run on the calling thread. An OpenMP region costs microseconds
// on an idle machine and milliseconds on an oversubscribed one, and a step launches dozens of
// small kernels. A file that includes this header launches kernels (iris_kernel_sources).
#pragma once

#include "exec/parallel_for.h"

namespace iris::sim {

constexpr int64_t kSerialBelow = 16384;

template <typename Body>
void launch(Backend backend, const char* what, int64_t n, Body body) {
    if (backend == Backend::cpu && n < kSerialBelow) {
        for (int64_t i = 0; i < n; ++i) body(i);
        return;
    }
    parallel_for(backend, what, n, body);
}

}  // namespace iris::sim
