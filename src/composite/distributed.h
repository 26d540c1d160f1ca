// One frame of a decomposed volume over MPI: every rank renders its own brick, a range that is not
// fixed becomes the range over all ranks (render/range.h), and the images are composited in
// visibility order.
#pragma once

#include <mpi.h>

#include "composite/compositor.h"
#include "composite/decomposition.h"
#include "composite/resident.h"
#include "render/range.h"
#include "render/renderer.h"

namespace iris {

struct FrameStats {
    RenderTimings render;       // this rank's
    double render_max_ms = 0;   // the slowest rank's ray casting
    CompositeStats composite;
};

// The reductions of render/range.h over the ranks of `comm`, each a collective that every rank calls
// in the same order (resolve_ranges does, from the same scene). A rank whose own part throws takes
// part with nothing (an empty range, no cells) and keeps the first message in `problem`, so that
// no rank is left waiting; without `problem` the exception propagates after the collective.
RangeReduction mpi_range_reduction(MPI_Comm comm, Renderer& renderer, const Scene& scene, std::string* problem = nullptr);

// Collective over `comm`, whose size must equal the decomposition's brick count; rank r renders
// brick r (its renderer's domain). Returns the composite on the display rank (or all). With a
// `resident` compositor (of the renderer's backend) the images are composited where they were
// rendered (on the GPU for CUDA); without, on the host. With `rgb8` (alpha and iso), the display
// rank receives the finished 8-bit frame there instead (composite_rgb8) and the image returned
// carries only its size and mode.
LocalImage render_distributed(MPI_Comm comm, Renderer& renderer, Grid grid, Decomposition decomposition,
                              const Scene& scene, RenderOptions options, const CompositeOptions& composite_options,
                              FrameStats* stats = nullptr, ResidentCompositor* resident = nullptr,
                              std::vector<uint8_t>* rgb8 = nullptr);

}  // namespace iris
