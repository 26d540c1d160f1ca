// Sort-last rendering of a decomposed volume within one process: every brick is loaded with its
// guard cells only, rendered on its own, and the images are blended in visibility order. The
// same path a distributed run takes, without MPI (iris-render without mpirun, and the tests).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "composite/decomposition.h"
#include "render/renderer.h"

namespace iris {

struct BrickField {
    std::string name;
    int components = 1;
    std::vector<float> values;  // the stored cells [data_lo, data_lo + extent), x fastest
};

// The view of a loaded brick field: scalars, or 3-vectors interleaved per cell.
FieldView brick_field_view(const float* data, int components, Int3 data_lo, Int3 extent);

// Loads every field of the cells [data_lo, data_lo + extent).
using BrickLoader = std::function<std::vector<BrickField>(Int3 data_lo, Int3 extent)>;

// The stored region of a brick: the brick plus `guard` cells each side, clamped to the volume.
// render_serial loads required_guard(scene, options) layers.
void guarded_region(Grid grid, Brick brick, int guard, Int3& data_lo, Int3& extent);

struct SerialTimings {
    RenderTimings render;  // summed over bricks
    double load_ms = 0, composite_ms = 0;
};

LocalImage render_serial(Backend backend, Grid grid, Decomposition decomposition, const BrickLoader& load, const Scene& scene, RenderOptions options,
                         SerialTimings* timings = nullptr);

}  // namespace iris
