// Strong scaling as in the thesis's section 7.1.3: the total grid and the image stay fixed while
// the ranks grow, so each brick (and each ray's share of samples) shrinks. On one GPU the ranks
// share the device, so the sum of the bricks' work stays constant: what shrinks is the slowest
// rank's share, what grows is the compositing.
#include "bench/strong_benchmark.h"

#include <mpi.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bench/results.h"
#include "bench/workload.h"
#include "composite/decomposition.h"
#include "composite/distributed.h"
#include "composite/serial.h"
#include "core/error.h"
#include "io/synthetic.h"

namespace iris {

Int3 near_cubic_split(Int3 grid, int ranks) {
    std::vector<int> factors;
    for (int n = ranks, f = 2; n > 1;) {
        if (n % f == 0) {
            factors.push_back(f);
            n /= f;
        } else {
            ++f;
        }
    }
    Int3 bricks{1, 1, 1};
    for (auto f = factors.rbegin(); f != factors.rend(); ++f) {
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (grid[a] / bricks[a] > grid[axis] / bricks[axis]) axis = a;
        bricks[axis] *= *f;
    }
    return bricks;
}

int strong_benchmark(Backend backend, Int3 cells, int width, int height, int repeats, bool resident) {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    Grid grid{cells, {1, 1, 1}, {0, 0, 0}};
    Decomposition decomposition{near_cubic_split(cells, size)};
    for (int a = 0; a < 3; ++a)
        if (decomposition.bricks[a] > cells[a]) throw Error("strong: more bricks than cells along an axis");
    Brick brick = brick_of(grid, decomposition, rank);
    Scene scene = wake_scene("J+E", grid, width, height);
    RenderOptions options;
    Renderer renderer(backend);
    renderer.set_domain(grid, brick);
    Int3 lo, extent;
    guarded_region(grid, brick, required_guard(scene, options), lo, extent);
    std::vector<Buffer<float>> memory;
    for (const char* field : {"J", "E"}) {
        // Made where it is rendered: the brick and its guards, as a simulation would hold them.
        memory.emplace_back(backend, size_t(extent.x) * extent.y * extent.z * 3);
        fill_example(backend, "wake", field, cells, lo, extent, memory.back().data());
        renderer.set_field(field, brick_field_view(memory.back().data(), 3, lo, extent));
    }
    ResidentCompositor compositor(backend);
    CompositeOptions composite_options;  // auto: what the in situ plugin would pick
    FrameStats stats;
    auto frame = [&] {
        return render_distributed(MPI_COMM_WORLD, renderer, grid, decomposition, scene, options, composite_options,
                                  &stats, resident ? &compositor : nullptr);
    };
    for (int i = 0; i < 3; ++i) frame();  // warm-up: tables, textures, staging buffers
    std::vector<double> raycast, composite, whole;
    long long bytes = 0;
    for (int i = 0; i < repeats; ++i) {
        synchronize(backend);
        MPI_Barrier(MPI_COMM_WORLD);
        double t = MPI_Wtime();
        frame();
        double times[2] = {(MPI_Wtime() - t) * 1e3, stats.composite.exchange_ms + stats.composite.gather_ms};
        MPI_Allreduce(MPI_IN_PLACE, times, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        whole.push_back(times[0]);
        composite.push_back(times[1]);
        raycast.push_back(stats.render_max_ms);
        bytes = stats.composite.bytes_sent;
    }
    MPI_Allreduce(MPI_IN_PLACE, &bytes, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    // Samples of this brick (both sources): the slowest brick's share is what the frame waits for.
    double samples = count_samples(scene, grid, &brick) * double(scene.sources.size()), most = samples, total = samples;
    MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    if (rank == 0) {
        Spread r = spread(raycast), c = spread(composite), w = spread(whole);
        const char* strategy = size > 1 ? strategy_name(stats.composite.strategy) : "none";
        std::printf("# iris-bench strong on %s (%s backend), %d ranks (%dx%dx%d bricks of %dx%dx%d), %dx%d, J+E, "
                    "%s compositing (%s), %d repeats after 3 warm-up frames\n",
                    device_name(backend).c_str(), backend_name(backend), size, decomposition.bricks.x,
                    decomposition.bricks.y, decomposition.bricks.z, cells.x, cells.y, cells.z, width, height,
                    resident ? "resident" : "host", strategy, repeats);
        std::printf("%6s %12s %12s %12s %12s %14s\n", "ranks", "raycast_ms", "composite_ms", "frame_ms", "max_Msamples",
                    "sent_B/rank");
        std::printf("%6d %12.3f %12.3f %12.3f %12.2f %14.0f\n", size, r.median, c.median, w.median, most * 1e-6,
                    double(bytes) / size);
        write_result({{"part", "strong"}, {"ranks", size}, {"grid", {cells.x, cells.y, cells.z}},
                      {"bricks", {decomposition.bricks.x, decomposition.bricks.y, decomposition.bricks.z}},
                      {"image", {width, height}}, {"sources", "J+E"}, {"backend", backend_name(backend)},
                      {"device", device_name(backend)}, {"resident", resident}, {"compositor", strategy},
                      {"repeats", repeats}, {"warmup", 3}, {"raycast_ms", to_json(r)}, {"composite_ms", to_json(c)},
                      {"frame_ms", to_json(w)}, {"samples_slowest_rank", most}, {"samples_total", total},
                      {"sent_bytes_per_rank", double(bytes) / size}});
    }
    return 0;
}

}  // namespace iris
