// Counter-based random numbers: a value is a pure function of (seed, global cell, particle,
// stream), so the particles of a cell are the same whatever the decomposition or the backend.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/platform.h"

namespace iris::sim {

IRIS_CPU_GPU IRIS_INLINE uint64_t mix64(uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// Uniform in [0, 1) with 24 random bits (exact in float).
IRIS_CPU_GPU IRIS_INLINE float uniform(uint64_t seed, uint64_t cell, uint64_t particle, uint64_t stream) {
    uint64_t h = mix64(seed ^ mix64(cell ^ mix64(particle * 0x100000001b3ull + stream)));
    return float(h >> 40) * (1.0f / 16777216.0f);
}

// Standard normal (Box–Muller on two uniforms of consecutive streams).
IRIS_CPU_GPU IRIS_INLINE float normal(uint64_t seed, uint64_t cell, uint64_t particle, uint64_t stream) {
    float a = uniform(seed, cell, particle, 2 * stream);
    float b = uniform(seed, cell, particle, 2 * stream + 1);
    float r = sqrtf(-2.0f * logf(1.0f - a));  // 1 - a in (0, 1]
    return r * cosf(6.28318530718f * b);
}

}  // namespace iris::sim
