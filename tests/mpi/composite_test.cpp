// Sort-last compositing under mpirun: for every strategy, mode, camera and the decompositions given
// on the command line (their brick count equal to the number of ranks), the composite of the
// bricks equals the single-rank render of the whole volume.
//   mpirun -np 4 iris_mpi_tests 2 2 1  1 2 2
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "composite/distributed.h"
#include "composite/serial.h"
#include "image_compare.h"
#include "io/synthetic.h"
#include "render/finish.h"

using namespace iris;

namespace {

int rank = 0, size = 1, passed = 0, failed = 0;
// The bricks render (and the resident compositor blends) on IRIS_TEST_BACKEND (cpu by default); the
// reference is always the CPU's whole render. The GPU's texture sampling differs from the CPU by up
// to ~2.5e-3 (tests/gpu), which then bounds the comparison instead of 1e-5.
Backend backend = Backend::cpu;
float tolerance = 1e-5f;

void check(bool ok, const std::string& what) {
    if (ok) {
        ++passed;
    } else {
        ++failed;
        std::printf("FAIL (rank %d): %s\n", rank, what.c_str());
    }
}

const char* kSources = R"({"sources": [
  {"name": "a", "transfer_function": {"colormap": "red-green", "opacity": {"erf": {"slope": 4, "offset_x": 0.5, "offset_y": 0.2}}}},
  {"name": "b", "range": [0, 1.5], "transfer_function": {"colormap": "temperature", "opacity": {"points": [[0, 0], [0.4, 0.05], [1, 0.3]]}}}]})";

struct Brickset {
    Grid grid;
    Decomposition decomposition;
    std::vector<Buffer<float>> memory;
    Renderer renderer{backend};
    ResidentCompositor resident{backend};
};

// This rank's brick and its guards, made where they are used (as a simulation would hold them).
void load(Brickset& b, int guard) {
    Brick brick = brick_of(b.grid, b.decomposition, rank);
    b.renderer.set_domain(b.grid, brick);
    Int3 lo, extent;
    guarded_region(b.grid, brick, guard, lo, extent);
    b.memory.clear();
    for (int s = 0; s < 2; ++s) {
        long long cells = (long long)extent.x * extent.y * extent.z;
        b.memory.emplace_back(backend, size_t(std::max(cells, 1LL)));
        if (cells > 0) fill_example(backend, "blobs", "density", b.grid.cells, lo, extent, b.memory.back().data(), 40 + s);
        b.renderer.set_field(s == 0 ? "a" : "b", scalar_view(b.memory.back().data(), lo, extent));
    }
}

LocalImage whole_render(Grid grid, const Scene& scene, const RenderOptions& options) {
    Renderer whole(Backend::cpu);
    whole.set_domain(grid, Brick{{0, 0, 0}, grid.cells});
    std::vector<float> a = make_example("blobs", "density", grid.cells, 40), b = make_example("blobs", "density", grid.cells, 41);
    Buffer<float> ma(Backend::cpu, a.size()), mb(Backend::cpu, b.size());
    ma.upload(a.data(), a.size());
    mb.upload(b.data(), b.size());
    whole.set_field("a", scalar_view(ma.data(), {0, 0, 0}, grid.cells));
    whole.set_field("b", scalar_view(mb.data(), {0, 0, 0}, grid.cells));
    return whole.render(scene, options);
}

CameraSpec camera_towards(Grid grid, Vec3 direction, float distance_scale, bool orthographic = false) {
    Box box = grid_box(grid);
    Vec3 centre = (box.lo + box.hi) * 0.5f;
    CameraSpec c;
    c.position = centre + normalize(direction) * (length(box.hi - box.lo) * distance_scale);
    c.focus = centre;
    c.up = std::fabs(normalize(direction).y) > 0.9f ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
    c.fov_y_deg = 40;
    c.orthographic = orthographic;
    c.ortho_height = length(box.hi - box.lo);
    return c;
}

void run_decomposition(Int3 bricks, Grid grid) {
    Brickset set;
    set.grid = grid;
    set.decomposition = Decomposition{bricks};
    std::vector<CameraSpec> cameras{camera_towards(grid, {0.4f, 0.7f, 1}, 1.5f),     // outside, oblique
                                    camera_towards(grid, {0.3f, -0.5f, 0.2f}, 0.15f),  // inside the volume
                                    camera_towards(grid, {0, 0, 1}, 1.5f),            // along an axis
                                    camera_towards(grid, {-0.6f, 0.4f, -0.7f}, 1.5f, true)};
    struct Way {
        Strategy strategy;
        int radix;
    };
    const Way ways[] = {{Strategy::direct_send, 4}, {Strategy::binary_swap, 2}, {Strategy::radix_k, 2},
                        {Strategy::radix_k, 3}, {Strategy::radix_k, 4}, {Strategy::automatic, 4}};
    RenderOptions options;
    options.termination = 0;
    for (Mode mode : {Mode::alpha, Mode::mip, Mode::iso}) {
        Scene scene = parse_scene(kSources);
        scene.width = 40;
        scene.height = 32;
        scene.mode = mode;
        scene.weight_a = 0.7f;
        scene.iso_value = 0.45f;
        load(set, required_guard(scene, options));
        for (size_t c = 0; c < cameras.size(); ++c) {
            scene.camera = cameras[c];
            scene.camera_set = true;
            RgbImage expected;
            if (rank == 0) expected = finish_image(whole_render(grid, scene, options), scene);
            for (const Way& way : ways)
                for (bool resident : {false, true}) {
                    CompositeOptions co;
                    co.strategy = way.strategy;
                    co.radix = way.radix;
                    FrameStats frame;
                    LocalImage image = render_distributed(MPI_COMM_WORLD, set.renderer, grid, set.decomposition, scene,
                                                          options, co, &frame, resident ? &set.resident : nullptr);
                    if (rank == 0) {
                        float d = test::max_difference(finish_image(image, scene), expected);
                        char what[200];
                        std::snprintf(what, sizeof what, "%s %dx%dx%d camera %zu %s k=%d %s: max difference %.3g",
                                      mode_name(mode), bricks.x, bricks.y, bricks.z, c,
                                      strategy_name(frame.composite.strategy), way.radix, resident ? "resident" : "host", d);
                        check(d < tolerance, what);
                    }
                }
        }
    }
    // Narrow colour channels, dense messages, the image on every rank, another display rank.
    Scene scene = parse_scene(kSources);
    scene.width = 48;
    scene.height = 40;
    scene.camera = cameras[0];
    scene.camera_set = true;
    load(set, required_guard(scene, options));
    RgbImage expected = finish_image(whole_render(grid, scene, options), scene);
    for (int variant = 0; variant < 6; ++variant) {
        bool resident = variant >= 3;
        CompositeOptions co;
        co.strategy = Strategy::radix_k;
        co.radix = 2;
        if (variant % 3 == 0) co.format = PixelFormat::float16;
        if (variant % 3 == 1) co.sparse = false;
        if (variant % 3 == 2) {
            co.to_all = true;
            co.display_rank = size - 1;
        }
        LocalImage image = render_distributed(MPI_COMM_WORLD, set.renderer, grid, set.decomposition, scene, options, co,
                                              nullptr, resident ? &set.resident : nullptr);
        bool receives = co.to_all || rank == co.display_rank;
        if (receives) {
            float d = test::max_difference(finish_image(image, scene), expected);
            check(d < (variant % 3 == 0 ? 2e-3f + tolerance : tolerance),
                  "variant " + std::to_string(variant) + " max difference " + std::to_string(d));
        } else {
            check(image.rgba.empty(), "a rank that is not the display rank gets no image");
        }
    }
    // The finished 8-bit frame gathered instead of float records (alpha and iso): every byte within
    // one step of the host's finish_image of the single-rank render, for both paths and to_all.
    for (Mode mode : {Mode::alpha, Mode::iso}) {
        scene.mode = mode;
        scene.background = {0.1f, 0.2f, 0.35f};
        load(set, required_guard(scene, options));
        RgbImage finished = finish_image(whole_render(grid, scene, options), scene);
        for (int variant = 0; variant < 4; ++variant) {
            bool resident = variant >= 2;
            CompositeOptions co;
            co.strategy = variant % 2 ? Strategy::binary_swap : Strategy::direct_send;
            co.to_all = variant == 3;
            std::vector<uint8_t> rgb;
            LocalImage shape = render_distributed(MPI_COMM_WORLD, set.renderer, grid, set.decomposition, scene, options,
                                                  co, nullptr, resident ? &set.resident : nullptr, &rgb);
            std::string what = std::string("rgb8 ") + mode_name(mode) + " " + strategy_name(co.strategy) +
                               (resident ? " resident" : " host") + (co.to_all ? " to all" : "");
            check(shape.width == scene.width && shape.height == scene.height, what + ": image size");
            if (co.to_all || rank == 0) {
                int worst = 0;
                bool sized = rgb.size() == finished.pixels.size() * 3;
                for (size_t i = 0; sized && i < finished.pixels.size(); ++i) {
                    const Vec3 c = finished.pixels[i];
                    const float channel[3] = {c.x, c.y, c.z};
                    for (int k = 0; k < 3; ++k)
                        worst = std::max(worst, std::abs(int(rgb[3 * i + k]) - int(to_byte(channel[k]))));
                }
                check(sized && worst <= 1, what + ": max byte difference " + std::to_string(worst));
            } else {
                check(rgb.empty(), what + ": a rank that is not the display rank gets no bytes");
            }
        }
    }
    scene.mode = Mode::mip;
    std::vector<uint8_t> rgb;
    bool refused = false;
    try {
        render_distributed(MPI_COMM_WORLD, set.renderer, grid, set.decomposition, scene, options, CompositeOptions{}, nullptr,
                           nullptr, &rgb);
    } catch (const Error&) {
        refused = true;
    }
    check(refused, "rgb8 refuses mip (coloured after compositing)");
}

}  // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (const char* b = std::getenv("IRIS_TEST_BACKEND")) {
        if (std::string(b) == "cuda" && !cuda_available()) {
            if (rank == 0) std::printf("no CUDA device: skipped\n");
            MPI_Finalize();
            return 77;
        }
        backend = parse_backend(b);
        if (backend == Backend::cuda) tolerance = 3e-3f;
    }
    if (argc < 4 || (argc - 1) % 3 != 0) {
        if (rank == 0) std::fprintf(stderr, "usage: iris_mpi_tests PX PY PZ [PX PY PZ ...]\n");
        MPI_Finalize();
        return 2;
    }
    try {
        for (int i = 1; i + 2 < argc; i += 3) {
            Int3 bricks{std::atoi(argv[i]), std::atoi(argv[i + 1]), std::atoi(argv[i + 2])};
            run_decomposition(bricks, Grid{{20, 18, 22}, {1, 0.9f, 1.1f}, {-3, 1, 2}});
        }
        // Bricks with no cells: five bricks along an axis of three cells.
        if (size == 5) run_decomposition({5, 1, 1}, Grid{{3, 16, 14}, {1, 1, 1}, {0, 0, 0}});
    } catch (const std::exception& e) {
        std::printf("FAIL (rank %d): %s\n", rank, e.what());
        ++failed;
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    int totals[2] = {passed, failed};
    MPI_Allreduce(MPI_IN_PLACE, totals, 2, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    if (rank == 0) std::printf("composite over %d ranks: %d passed, %d failed\n", size, totals[0], totals[1]);
    MPI_Finalize();
    return totals[1] == 0 ? 0 : 1;
}
