// Atomic updates usable from kernels on both backends (atomicAdd on the GPU, an OpenMP atomic on
// the CPU): many particles deposit into one cell, many cells count into one histogram bin.
#pragma once

#include <cstdint>

#include "core/platform.h"

#if !defined(__CUDA_ARCH__)
#include <omp.h>
#endif

namespace iris {

IRIS_CPU_GPU IRIS_INLINE void atomic_add(float* target, float value) {
#if IRIS_DEVICE_PASS
    atomicAdd(target, value);
#else
#pragma omp atomic
    *target += value;
#endif
}

// Returns the value before the increment (a slot index for lock-free appends).
IRIS_CPU_GPU IRIS_INLINE int atomic_increment(int* counter) {
#if IRIS_DEVICE_PASS
    return atomicAdd(counter, 1);
#else
    int old;
#pragma omp atomic capture
    {
        old = *counter;
        *counter += 1;
    }
    return old;
#endif
}

IRIS_CPU_GPU IRIS_INLINE void atomic_add(unsigned long long* target, unsigned long long value) {
#if IRIS_DEVICE_PASS
    atomicAdd(target, value);
#else
#pragma omp atomic
    *target += value;
#endif
}

}  // namespace iris
