#include "composite/distributed.h"

#include <cmath>

#include "core/error.h"

namespace iris {

LocalImage render_distributed(MPI_Comm comm, Renderer& renderer, Grid grid, Decomposition decomposition,
                              const Scene& scene, RenderOptions options, const CompositeOptions& composite_options,
                              FrameStats* stats, ResidentCompositor* resident) {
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
        result = resident->composite(comm, mine, order, composite_options, &composite_stats);
    } else {
        LocalImage mine = renderer.render(scene, options);
        std::vector<int> order = visibility_order(grid, decomposition, make_camera_frame(scene.camera, mine.width, mine.height));
        result = composite(comm, std::move(mine), order, composite_options, &composite_stats);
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
