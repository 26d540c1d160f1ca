#include "composite/distributed.h"

#include <cmath>
#include <exception>
#include <string>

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

RangeReduction mpi_range_reduction(MPI_Comm comm, Renderer& renderer, const Scene& scene, std::string* problem) {
    // The lambdas are called within resolve_ranges, while comm, renderer and scene are alive.
    auto failed = [problem](const std::exception& e) {
        if (problem && problem->empty()) *problem = e.what();
        return problem != nullptr;
    };
    RangeReduction r;
    r.min_max = [=, &renderer, &scene](int source) {
        std::pair<float, float> range{INFINITY, -INFINITY};
        std::exception_ptr error;
        try {
            range = renderer.local_range(scene, source);
        } catch (const std::exception& e) {
            if (!failed(e)) error = std::current_exception();
        }
        MPI_Allreduce(MPI_IN_PLACE, &range.first, 1, MPI_FLOAT, MPI_MIN, comm);
        MPI_Allreduce(MPI_IN_PLACE, &range.second, 1, MPI_FLOAT, MPI_MAX, comm);
        if (error) std::rethrow_exception(error);
        return range;
    };
    r.histogram = [=, &renderer, &scene](int source, uint32_t prefix, int shift) {
        std::vector<unsigned long long> counts(size_t(kKeyBins) + 2, 0);
        std::exception_ptr error;
        try {
            counts = renderer.local_key_histogram(scene, source, prefix, shift);
        } catch (const std::exception& e) {
            if (!failed(e)) error = std::current_exception();
        }
        MPI_Allreduce(MPI_IN_PLACE, counts.data(), int(counts.size()), MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm);
        if (error) std::rethrow_exception(error);
        return counts;
    };
    return r;
}

LocalImage render_distributed(MPI_Comm comm, Renderer& renderer, Grid grid, Decomposition decomposition,
                              const Scene& scene, RenderOptions options, const CompositeOptions& composite_options,
                              FrameStats* stats, ResidentCompositor* resident, std::vector<uint8_t>* rgb8) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    if (size != decomposition.count())
        throw Error("decomposition: " + std::to_string(decomposition.count()) + " bricks for " + std::to_string(size) +
                    " ranks");
    resolve_ranges(scene, options, mpi_range_reduction(comm, renderer, scene));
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
