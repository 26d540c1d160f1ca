// Where a rank's brick lives in memory. Every grid array (E, B, J, scratch) stores the owned
// cells plus `guard` cells on each side, x fastest, one component after the other. Kernels index
// with storage coordinates s = global cell - lo + guard, in [0, extent).
#pragma once

#include <cstdint>

#include "core/vec.h"

namespace iris::sim {

struct Layout {
    Int3 lo{0, 0, 0};     // first owned cell, window (global) indices
    Int3 cells{1, 1, 1};  // owned cells
    int guard = 3;
    Int3 extent{1, 1, 1}; // stored cells per axis: cells + 2 guard

    static Layout make(Int3 lo, Int3 cells, int guard) {
        return {lo, cells, guard, {cells.x + 2 * guard, cells.y + 2 * guard, cells.z + 2 * guard}};
    }
    IRIS_CPU_GPU int64_t volume() const { return int64_t(extent.x) * extent.y * extent.z; }
    IRIS_CPU_GPU int64_t index(int i, int j, int k) const {
        return i + int64_t(extent.x) * (j + int64_t(extent.y) * k);
    }
    IRIS_CPU_GPU int64_t stride(int axis) const {
        return axis == 0 ? 1 : (axis == 1 ? int64_t(extent.x) : int64_t(extent.x) * extent.y);
    }
    IRIS_CPU_GPU int64_t owned_volume() const { return int64_t(cells.x) * cells.y * cells.z; }
    // Storage index of the n-th owned cell (x fastest), for kernels over owned cells only.
    IRIS_CPU_GPU int64_t owned_index(int64_t n) const {
        int i = int(n % cells.x);
        int j = int((n / cells.x) % cells.y);
        int k = int(n / (int64_t(cells.x) * cells.y));
        return index(i + guard, j + guard, k + guard);
    }
};

// A box of storage cells [lo, hi).
struct Box3 {
    Int3 lo, hi;
    IRIS_CPU_GPU int64_t volume() const { return int64_t(hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z); }
};

// Three components of a grid vector, each an array over the layout's storage.
struct VectorField {
    float* c[3] = {nullptr, nullptr, nullptr};
};

}  // namespace iris::sim
