// Where the particles' deposits accumulate on both backends (the atomics themselves are
// exec/atomic.h's).
#pragma once

#include <cstdint>

#include "core/platform.h"
#include "exec/atomic.h"

#if !defined(__CUDA_ARCH__)
#include <omp.h>
#endif

namespace iris::sim {

// Where a deposit kernel accumulates: on the GPU every add is an atomicAdd into the one array;
// on the CPU each OpenMP thread adds plainly into its own copy (`copy_stride` floats apart; thread
// 0's copy is the array itself), and the copies are summed after the kernel. An uncontended CPU
// atomic costs as much as the rest of the particle's work, so private copies are 3-5x faster.
struct DepositTarget {
    float* base = nullptr;
    int64_t copy_stride = 0;
    // The array of the calling thread; call once per particle.
    IRIS_CPU_GPU IRIS_INLINE float* mine() const {
#if IRIS_DEVICE_PASS
        return base;
#else
        return base + int64_t(omp_get_thread_num()) * copy_stride;
#endif
    }
    IRIS_CPU_GPU IRIS_INLINE static void add(float* array, int64_t index, float value) {
#if IRIS_DEVICE_PASS
        atomicAdd(array + index, value);
#else
        array[index] += value;
#endif
    }
};

}  // namespace iris::sim
