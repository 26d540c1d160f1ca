// Particle shapes (assignment functions) of order 1 (CIC, cloud in cell) and 2 (TSC, triangular
// shaped cloud). A shape maps a position in node coordinates (node i sits at x = i) to the first
// node it touches and one weight per touched node; the weights sum to 1.
#pragma once

#include <cmath>

#include "core/platform.h"

namespace iris::sim {

template <int Order>
struct Shape;

template <>
struct Shape<1> {
    static constexpr int support = 2;
    IRIS_CPU_GPU IRIS_INLINE static int first_node(float x) { return int(floorf(x)); }
    // Weights of nodes first, first+1. x - floor(x) is exact in floating point.
    IRIS_CPU_GPU IRIS_INLINE static void weights(float x, int first, float* w) {
        float f = x - float(first);
        w[0] = 1.0f - f;
        w[1] = f;
    }
};

template <>
struct Shape<2> {
    static constexpr int support = 3;
    IRIS_CPU_GPU IRIS_INLINE static int first_node(float x) { return int(floorf(x + 0.5f)) - 1; }
    // Weights of nodes first .. first+2, the nearest node in the middle.
    IRIS_CPU_GPU IRIS_INLINE static void weights(float x, int first, float* w) {
        float d = x - float(first + 1);  // in [-0.5, 0.5)
        float a = 0.5f - d, b = 0.5f + d;
        w[0] = 0.5f * a * a;
        w[1] = 0.75f - d * d;
        w[2] = 0.5f * b * b;
    }
};

}  // namespace iris::sim
