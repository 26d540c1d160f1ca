// Reconstruction of a source between cell centres (docs/RENDERING.md, "The contract"). All samplers
// take `u`, the continuous global cell-centre coordinate (cell (i,j,k) is at u = (i,j,k)), already
// clamped to [0, n-1] so that within half a cell of the volume's outer faces the value is the edge
// value. Three ways to fetch:
//   DirectSampler  - the field itself, applying the expression at each of the eight cells,
//   DenseSampler   - a derived scalar copy of the brick in plain memory (software trilinear),
//   TextureSampler - that copy in a CUDA 3D texture (hardware trilinear, 8-bit fractional weights).
#pragma once

#include <cstdint>

#include "render/field.h"

#if defined(__CUDACC__)
#include <cuda_runtime.h>
#endif

namespace iris {

// Software trilinear or nearest reconstruction over any cell fetch. `lo`/`hi` bound the stored cells
// (inclusive), so a caller with too few guard cells reads the nearest stored cell instead of
// leaving the array.
template <typename Fetch>
IRIS_CPU_GPU IRIS_INLINE float reconstruct(Vec3 u, Int3 lo, Int3 hi, bool nearest, const Fetch& fetch) {
    if (nearest) {
        int i = clampi(int(floorf(u.x + 0.5f)), lo.x, hi.x);
        int j = clampi(int(floorf(u.y + 0.5f)), lo.y, hi.y);
        int k = clampi(int(floorf(u.z + 0.5f)), lo.z, hi.z);
        return fetch(i, j, k);
    }
    float fx = floorf(u.x), fy = floorf(u.y), fz = floorf(u.z);
    float wx = u.x - fx, wy = u.y - fy, wz = u.z - fz;
    int i0 = clampi(int(fx), lo.x, hi.x), i1 = clampi(int(fx) + 1, lo.x, hi.x);
    int j0 = clampi(int(fy), lo.y, hi.y), j1 = clampi(int(fy) + 1, lo.y, hi.y);
    int k0 = clampi(int(fz), lo.z, hi.z), k1 = clampi(int(fz) + 1, lo.z, hi.z);
    float c00 = fetch(i0, j0, k0) * (1 - wx) + fetch(i1, j0, k0) * wx;
    float c10 = fetch(i0, j1, k0) * (1 - wx) + fetch(i1, j1, k0) * wx;
    float c01 = fetch(i0, j0, k1) * (1 - wx) + fetch(i1, j0, k1) * wx;
    float c11 = fetch(i0, j1, k1) * (1 - wx) + fetch(i1, j1, k1) * wx;
    float c0 = c00 * (1 - wy) + c10 * wy;
    float c1 = c01 * (1 - wy) + c11 * wy;
    return c0 * (1 - wz) + c1 * wz;
}

struct DirectSampler {
    FieldView field;
    Expression expression;
    bool nearest = false;

    IRIS_CPU_GPU IRIS_INLINE float operator()(Vec3 u) const {
        Int3 lo = field.data_lo;
        Int3 hi{lo.x + field.extent.x - 1, lo.y + field.extent.y - 1, lo.z + field.extent.z - 1};
        return reconstruct(u, lo, hi, nearest,
                           [&](int i, int j, int k) { return field_value(field, expression, i, j, k); });
    }
};

struct DenseSampler {
    const float* values = nullptr;  // extent.x * extent.y * extent.z, x fastest
    Int3 data_lo, extent;
    bool nearest = false;

    IRIS_CPU_GPU IRIS_INLINE float operator()(Vec3 u) const {
        Int3 hi{data_lo.x + extent.x - 1, data_lo.y + extent.y - 1, data_lo.z + extent.z - 1};
        const float* v = values;
        Int3 lo = data_lo, e = extent;
        return reconstruct(u, lo, hi, nearest, [&](int i, int j, int k) {
            return v[(long long)(i - lo.x) + (long long)e.x * ((j - lo.y) + (long long)e.y * (k - lo.z))];
        });
    }
};

struct TextureSampler {
    uint64_t texture = 0;  // cudaTextureObject_t over the stored cells, filtering chosen at creation
    Int3 data_lo, extent;

    IRIS_CPU_GPU IRIS_INLINE float operator()(Vec3 u) const {
#if IRIS_DEVICE_PASS
        // Texel centres sit at integer + 1/2 in unnormalised coordinates. Clamp to the stored cells as
        // the software samplers do; the texture's own clamp then never triggers.
        float x = clampf(u.x - data_lo.x, 0.0f, float(extent.x - 1)) + 0.5f;
        float y = clampf(u.y - data_lo.y, 0.0f, float(extent.y - 1)) + 0.5f;
        float z = clampf(u.z - data_lo.z, 0.0f, float(extent.z - 1)) + 0.5f;
        return tex3D<float>(cudaTextureObject_t(texture), x, y, z);
#else
        return 0.0f;  // host pass of nvcc: never called, textures exist only on the device backend
#endif
    }
};

}  // namespace iris
