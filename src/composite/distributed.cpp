#include "composite/distributed.h"

#include <cmath>

#include "core/error.h"

namespace iris {

namespace {

template <typename Image>
LocalImage shape_of(const Image& image) {
    LocalImage shape;
    shape.width = image.width;
    shape.height = image.height;
    shape.mode = image.mode;
    return shape;
}

}  // namespace

LocalImage render_distributed(MPI_Comm comm, Renderer& renderer, Grid grid, Decomposition decomposition,
                              const Scene& scene, RenderOptions options, const CompositeOptions& composite_options,
                              FrameStats* stats, ResidentCompositor* resident, std::vector<uint8_t>* rgb8) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    if (size != decomposition.count())
        throw Error("decomposition: " + std::to_string(decomposition.count()) + " bricks for " + std::to_string(size) +
                    " ranks");
    for (size_t s = 0; s < scene.sources.size(); ++s) {
        if (!scene.sources[s].range_auto || options.global_range[s]) continue;
        auto local = renderer.local_range(scene, int(s));
        float low = local.first, high = local.second;
        MPI_Allreduce(MPI_IN_PLACE, &low, 1, MPI_FLOAT, MPI_MIN, comm);
        MPI_Allreduce(MPI_IN_PLACE, &high, 1, MPI_FLOAT, MPI_MAX, comm);
        options.global_range[s] = std::make_pair(low, high);
    }
    CompositeStats composite_stats;
    LocalImage result;
    if (resident) {
        if (resident->backend() != renderer.backend()) throw Error("composite: the resident compositor's backend differs from the renderer's");
        ResidentImage mine = renderer.render_resident(scene, options);
        std::vector<int> order = visibility_order(grid, decomposition, make_camera_frame(scene.camera, mine.width, mine.height));
        if (rgb8) {
            *rgb8 = resident->composite_rgb8(comm, mine, order, composite_options, scene.background, &composite_stats);
            result = shape_of(mine);
        } else {
            result = resident->composite(comm, mine, order, composite_options, &composite_stats);
        }
    } else {
        LocalImage mine = renderer.render(scene, options);
        std::vector<int> order = visibility_order(grid, decomposition, make_camera_frame(scene.camera, mine.width, mine.height));
        if (rgb8) {
            result = shape_of(mine);
            *rgb8 = composite_rgb8(comm, std::move(mine), order, composite_options, scene.background, &composite_stats);
        } else {
            result = composite(comm, std::move(mine), order, composite_options, &composite_stats);
        }
    }
    if (stats) {
        stats->render = renderer.timings();
        stats->render_max_ms = stats->render.raycast_ms;
        MPI_Allreduce(MPI_IN_PLACE, &stats->render_max_ms, 1, MPI_DOUBLE, MPI_MAX, comm);
        stats->composite = composite_stats;
    }
    return result;
}

}  // namespace iris
