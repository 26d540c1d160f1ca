// iris-bench composite (under mpirun): each strategy on RGBA float images of the thesis's sizes.
// Every rank holds a sub-image as a brick of a regular decomposition would: premultiplied colour
// over the screen rectangle its brick covers (about 1/P of the pixels plus overlap), transparent
// elsewhere, so sparse messages matter as they do in a real frame; --dense fills every pixel.
#include "bench/composite_benchmark.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "bench/results.h"
#include "composite/compositor.h"
#include "composite/resident.h"
#include "core/error.h"

namespace iris {

namespace {

LocalImage sub_image(int width, int height, int rank, int size, bool dense) {
    LocalImage image;
    image.width = width;
    image.height = height;
    image.mode = Mode::alpha;
    image.rgba.assign(size_t(width) * height, Vec4{0, 0, 0, 0});
    image.depth.assign(size_t(width) * height, INFINITY);
    // Bricks of a near-square 2D split of the screen, each widened by a tenth for perspective overlap.
    int columns = int(std::ceil(std::sqrt(double(size)))), rows = (size + columns - 1) / columns;
    int cx = rank % columns, cy = rank / columns;
    int x0 = std::max(0, int((cx - 0.1) * width / columns)), x1 = std::min(width, int((cx + 1.1) * width / columns));
    int y0 = std::max(0, int((cy - 0.1) * height / rows)), y1 = std::min(height, int((cy + 1.1) * height / rows));
    std::mt19937 random(rank + 1);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            if (!dense && (x < x0 || x >= x1 || y < y0 || y >= y1)) continue;
            float a = 0.2f + 0.6f * unit(random);
            image.rgba[size_t(y) * width + x] = {a * unit(random), a * unit(random), a * unit(random), a};
        }
    return image;
}

}  // namespace

int composite_benchmark(int repeats, bool dense, bool half, bool resident, bool finished, Backend backend,
                        const std::vector<std::pair<int, int>>& image_sizes) {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    std::vector<int> order(size);
    for (int i = 0; i < size; ++i) order[i] = i;
    std::vector<std::pair<int, int>> sizes = image_sizes;
    if (sizes.empty()) sizes = {{1024, 1024}, {1600, 1200}, {1920, 1080}, {4096, 4096}};
    const Strategy strategies[] = {Strategy::direct_send, Strategy::binary_swap, Strategy::radix_k};
    if (rank == 0) {
        std::printf("# iris-bench composite: %d ranks, %s images, %s colour, %s, %s, %d repeats (median, min, max of the slowest rank)\n",
                    size, dense ? "dense" : "sparse (brick rectangles)", half ? "float16" : "float32",
                    finished ? "gathering finished RGB8" : "gathering float RGBA",
                    resident ? (std::string("resident on ") + device_name(backend)).c_str() : "host", repeats);
        std::printf("%-12s %-10s %9s %9s %9s %14s %14s %14s\n", "strategy", "image", "median_ms", "min_ms", "max_ms",
                    "sent_B/rank", "dense_B/rank", "2(1-1/p)WH16");
    }
    ResidentCompositor compositor(resident ? backend : Backend::cpu);
    for (auto [width, height] : sizes) {
        LocalImage image = sub_image(width, height, rank, size, dense);
        Buffer<Vec4> rgba(resident ? backend : Backend::cpu, resident ? image.rgba.size() : 0);
        for (Strategy strategy : strategies) {
            CompositeOptions options;
            options.strategy = strategy;
            options.radix = 4;
            options.sparse = !dense;
            options.format = half ? PixelFormat::float16 : PixelFormat::float32;
            std::vector<double> times;
            CompositeStats stats;
            for (int i = 0; i < repeats + 2; ++i) {
                // Both compositors take their input over (alpha blends in place): copy it outside the timing.
                LocalImage handed;
                ResidentImage on_device;
                if (resident) {
                    rgba.upload(image.rgba.data(), image.rgba.size());
                    on_device = {backend, image.width, image.height, Mode::alpha, 0, rgba.data(), nullptr, nullptr};
                } else {
                    handed = image;
                }
                synchronize(backend);
                MPI_Barrier(MPI_COMM_WORLD);
                double t = MPI_Wtime();
                const Vec3 background{0.1f, 0.1f, 0.1f};
                if (resident && finished) compositor.composite_rgb8(MPI_COMM_WORLD, on_device, order, options, background, &stats);
                else if (resident) compositor.composite(MPI_COMM_WORLD, on_device, order, options, &stats);
                else if (finished) composite_rgb8(MPI_COMM_WORLD, std::move(handed), order, options, background, &stats);
                else composite(MPI_COMM_WORLD, std::move(handed), order, options, &stats);
                double ms = (MPI_Wtime() - t) * 1e3;
                MPI_Allreduce(MPI_IN_PLACE, &ms, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
                if (i >= 2) times.push_back(ms);  // two warm-up frames
            }
            long long sent[2] = {stats.bytes_sent, stats.bytes_dense};
            MPI_Allreduce(MPI_IN_PLACE, sent, 2, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
            Spread ms = spread(times);
            double theory = 2.0 * (1.0 - 1.0 / size) * width * height * 16;
            if (rank == 0) {
                char name[32];
                std::snprintf(name, sizeof name, "%dx%d", width, height);
                std::printf("%-12s %-10s %9.2f %9.2f %9.2f %14.0f %14.0f %14.0f\n", strategy_name(strategy), name,
                            ms.median, ms.low, ms.high, double(sent[0]) / size, double(sent[1]) / size, theory);
                std::fflush(stdout);
                write_result({{"part", "composite"}, {"ranks", size}, {"image", {width, height}},
                              {"strategy", strategy_name(strategy)}, {"resident", resident},
                              {"backend", resident ? backend_name(backend) : "cpu"},
                              {"device", resident ? device_name(backend) : device_name(Backend::cpu)},
                              {"sparse", !dense}, {"format", half ? "float16" : "float32"},
                              {"gather", finished ? "rgb8" : "float"}, {"repeats", repeats},
                              {"warmup", 2}, {"ms", to_json(ms)}, {"sent_bytes_per_rank", double(sent[0]) / size},
                              {"dense_bytes_per_rank", double(sent[1]) / size}, {"theory_bytes_per_rank", theory}});
            }
        }
    }
    return 0;
}

}  // namespace iris
