#include "composite/serial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "render/range.h"

namespace iris {

void guarded_region(Grid grid, Brick brick, int guard, Int3& data_lo, Int3& extent) {
    for (int a = 0; a < 3; ++a) {
        data_lo[a] = std::max(brick.lo[a] - guard, 0);
        extent[a] = std::min(brick.hi[a] + guard, grid.cells[a]) - data_lo[a];
    }
}

FieldView brick_field_view(const float* data, int components, Int3 data_lo, Int3 extent) {
    FieldView view = scalar_view(data, data_lo, extent);
    if (components == 3) {
        view.components = 3;
        view.component_stride = 1;
        view.stride_x = 3;
        view.stride_y = 3LL * extent.x;
        view.stride_z = 3LL * extent.x * extent.y;
    }
    return view;
}

LocalImage render_serial(Backend backend, Grid grid, Decomposition decomposition, const BrickLoader& load, const Scene& scene, RenderOptions options,
                         SerialTimings* timings) {
    using Clock = std::chrono::steady_clock;
    auto ms = [](Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); };
    SerialTimings local_timings;
    int guard = required_guard(scene, options);
    struct Part {
        std::unique_ptr<Renderer> renderer;
        std::vector<Buffer<float>> memory;
    };
    std::vector<Part> parts(decomposition.count());
    std::shared_ptr<TableCache> tables;
    for (int rank = 0; rank < decomposition.count(); ++rank) {
        auto start = Clock::now();
        Brick brick = brick_of(grid, decomposition, rank);
        Part& part = parts[rank];
        part.renderer = std::make_unique<Renderer>(backend, tables);
        tables = part.renderer->table_cache();
        part.renderer->set_domain(grid, brick);
        Int3 lo, extent;
        guarded_region(grid, brick, guard, lo, extent);
        for (BrickField& field : load(lo, extent)) {
            part.memory.emplace_back(backend, field.values.size());
            part.memory.back().upload(field.values.data(), field.values.size());
            part.renderer->set_field(field.name, brick_field_view(part.memory.back().data(), field.components, lo, extent));
        }
        local_timings.load_ms += ms(start);
    }
    // A range that is not fixed is the range over all bricks.
    RangeReduction over_bricks;
    over_bricks.min_max = [&](int source) {
        std::pair<float, float> range{INFINITY, -INFINITY};
        for (Part& part : parts) {
            auto r = part.renderer->local_range(scene, source);
            range = {std::min(range.first, r.first), std::max(range.second, r.second)};
        }
        return range;
    };
    over_bricks.histogram = [&](int source, uint32_t prefix, int shift) {
        std::vector<unsigned long long> sum(size_t(kKeyBins) + 2, 0);
        for (Part& part : parts) {
            std::vector<unsigned long long> counts = part.renderer->local_key_histogram(scene, source, prefix, shift);
            for (size_t i = 0; i < sum.size(); ++i) sum[i] += counts[i];
        }
        return sum;
    };
    resolve_ranges(scene, options, over_bricks);
    LocalImage result;
    std::vector<int> order = visibility_order(grid, decomposition, make_camera_frame(scene.camera, scene.width, scene.height));
    for (int rank : order) {
        LocalImage image = parts[rank].renderer->render(scene, options);
        const RenderTimings& t = parts[rank].renderer->timings();
        local_timings.render.prepare_ms += t.prepare_ms;
        local_timings.render.tables_ms += t.tables_ms;
        local_timings.render.raycast_ms += t.raycast_ms;
        local_timings.render.readback_ms += t.readback_ms;
        auto start = Clock::now();
        if (result.rgba.empty()) result = std::move(image);
        else blend_behind(result, image);
        local_timings.composite_ms += ms(start);
    }
    if (timings) *timings = local_timings;
    return result;
}

}  // namespace iris
