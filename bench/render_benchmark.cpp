// iris-bench render: the thesis's tables 7.1 and 7.2 and the 1080p target, on one device.
// Data are made on the device (no host transfer of gigabytes); every figure is the median of
// repeated frames after warm-up, timed with device events, with min and max beside it.
#include "bench/render_benchmark.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "bench/results.h"
#include "bench/workload.h"
#include "core/camera.h"
#include "core/error.h"
#include "io/synthetic.h"
#include "render/renderer.h"

namespace iris {

namespace {

struct Workload {
    std::string table;
    Int3 grid;
    int width, height;
    std::string sources;  // "J", "E", "J+E", "E+E"
    Sampling sampling = Sampling::automatic;
    bool skipping = true;
    int preview = 1;        // progressive refinement's preview factor
    int blocks_per_sm = 6;  // the ray caster's register cap (RenderOptions::blocks_per_sm)
    bool sparse = false;    // opacity zero below 0.3 of the range: empty space to skip
};

struct Result {
    double median = 0, low = 0, high = 0;
    double samples = 0;  // lattice samples per frame, summed over sources
    std::string sampling;
};

Result run(Backend backend, const Workload& w, int repeats) {
    Grid grid{w.grid, {1, 1, 1}, {0, 0, 0}};
    Renderer renderer(backend);
    renderer.set_domain(grid, Brick{{0, 0, 0}, w.grid});
    long long cells = (long long)w.grid.x * w.grid.y * w.grid.z;
    std::vector<Buffer<float>> memory;
    std::string fields = w.sources.find('J') != std::string::npos ? "J" : "";
    if (w.sources.find('E') != std::string::npos) fields += "E";
    for (char f : fields) {
        memory.emplace_back(backend, size_t(cells) * 3);
        fill_example(backend, "wake", std::string(1, f), w.grid, {0, 0, 0}, w.grid, memory.back().data());
        FieldView view = scalar_view(memory.back().data(), {0, 0, 0}, w.grid);
        view.components = 3;
        view.component_stride = 1;
        view.stride_x = 3;
        view.stride_y = 3LL * w.grid.x;
        view.stride_z = 3LL * w.grid.x * w.grid.y;
        renderer.set_field(std::string(1, f), view);
    }
    Scene scene = wake_scene(w.sources, grid, w.width, w.height, w.sparse);
    scene.sampling = w.sampling;
    scene.empty_space_skipping = w.skipping;
    RenderOptions options;
    options.preview_factor = w.preview;
    options.blocks_per_sm = w.blocks_per_sm;
    for (int i = 0; i < 3; ++i) renderer.render(scene, options);  // warm-up: tables, textures, caches
    std::vector<double> ms;
    for (int i = 0; i < repeats; ++i) {
        renderer.render(scene, options);
        ms.push_back(renderer.timings().raycast_ms);
    }
    Spread s = spread(ms);
    Result r;
    r.median = s.median;
    r.low = s.low;
    r.high = s.high;
    Scene counted = scene;
    counted.width = std::max(1, scene.width / w.preview);
    counted.height = std::max(1, scene.height / w.preview);
    counted.step = scene.step * w.preview;
    r.samples = count_samples(counted, grid) * double(scene.sources.size());
    r.sampling = renderer.sampling_used(scene, 0);
    return r;
}

}  // namespace

int render_benchmark(Backend backend, const std::string& which, int repeats, const std::string& sampling_name,
                     bool compare_options, bool quick) {
    Sampling sampling = Sampling::automatic;
    if (sampling_name == "direct") sampling = Sampling::direct;
    else if (sampling_name == "derived") sampling = Sampling::derived;
    else if (sampling_name == "texture") sampling = Sampling::texture;
    else if (sampling_name != "auto") throw Error("--sampling: expected auto, direct, derived or texture");

    std::vector<Workload> list;
    auto add = [&](const std::string& table, Int3 g, int w, int h, const std::string& s) {
        list.push_back({table, g, w, h, s, sampling, true});
    };
    bool all = which == "all";
    if (which == "smoke") add("smoke", {32, 64, 32}, 128, 96, "J+E");
    // --quick: the same tables at sizes a CI machine's CPU renders in a second (shape, not figures).
    if (all || which == "7.1") {
        std::vector<std::pair<int, int>> sizes = {{512, 512}, {1024, 1024}, {1280, 1024}, {1600, 1200},
                                                  {1920, 1200}, {2560, 1600}, {3840, 2160}};
        Int3 brick{64, 128, 128};
        if (quick) {
            sizes = {{64, 64}, {128, 128}, {160, 120}};
            brick = {16, 32, 32};
        }
        for (auto& s : sizes) add("7.1", brick, s.first, s.second, "J");
        for (auto& s : sizes) add("7.1", brick, s.first, s.second, "E");
    }
    if (all || which == "7.2") {
        std::vector<Int3> grids = {{256, 256, 256}, {256, 512, 256}, {256, 1024, 256}, {512, 1024, 256}};
        if (quick) grids = {{16, 16, 16}, {16, 32, 16}, {16, 64, 16}, {32, 64, 16}};
        for (Int3 g : grids) add("7.2", g, quick ? 64 : 512, quick ? 64 : 512, "J+E");
    }
    if (all || which == "target") {
        if (quick) add("target", {16, 64, 16}, 96, 54, "E+E");
        else add("target", {256, 1024, 256}, 1920, 1080, "E+E");
        if (compare_options) {
            Workload target = list.back();
            // Progressive refinement's preview frames, no register cap, and empty-space skipping on
            // data with empty space.
            for (int f : {2, 4}) {
                list.push_back(target);
                list.back().table = "preview/" + std::to_string(f);
                list.back().preview = f;
            }
            list.push_back(target);
            list.back().table = "target/free-registers";
            list.back().blocks_per_sm = 0;
            list.push_back(target);
            list.back().table = "target/8-blocks";
            list.back().blocks_per_sm = 8;
            for (bool skip : {true, false}) {
                list.push_back(target);
                list.back().table = skip ? "sparse" : "sparse-noskip";
                list.back().sparse = true;
                list.back().skipping = skip;
            }
        }
    }
    if (list.empty()) throw Error("render benchmark '" + which + "': expected 7.1, 7.2, target, all or smoke");

    char date[32];
    std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    std::printf("# iris-bench render on %s (%s backend), %s, %d repeats after 3 warm-up frames\n",
                device_name(backend).c_str(), backend_name(backend), date, repeats);
    std::printf("%-13s %-15s %-10s %-6s %-8s %9s %9s %9s %12s %10s\n", "table", "grid", "image", "src", "sampling",
                "median_ms", "min_ms", "max_ms", "Gsamples/s", "GTexel/s");
    for (const Workload& w : list) {
        Result r = run(backend, w, repeats);
        // Texels read: 8 per trilinear sample, 1 per nearest one.
        double texels_per_sample = 0;
        int count = 0;
        for (char c : w.sources)
            if (c != '+') {
                texels_per_sample += c == 'J' ? 1 : 8;
                ++count;
            }
        texels_per_sample /= count;
        char grid[32], image[32];
        std::snprintf(grid, sizeof grid, "%dx%dx%d", w.grid.x, w.grid.y, w.grid.z);
        std::snprintf(image, sizeof image, "%dx%d", w.width, w.height);
        std::printf("%-13s %-15s %-10s %-6s %-8s %9.3f %9.3f %9.3f %12.2f %10.1f\n", w.table.c_str(), grid, image,
                    w.sources.c_str(), r.sampling.c_str(), r.median, r.low, r.high, r.samples / r.median * 1e-6,
                    r.samples * texels_per_sample / r.median * 1e-6);
        std::fflush(stdout);
        write_result({{"part", "render"}, {"table", w.table}, {"grid", {w.grid.x, w.grid.y, w.grid.z}},
                      {"image", {w.width, w.height}}, {"sources", w.sources}, {"sampling", r.sampling},
                      {"backend", backend_name(backend)}, {"device", device_name(backend)}, {"repeats", repeats},
                      {"warmup", 3}, {"ms", {{"median", r.median}, {"min", r.low}, {"max", r.high}, {"n", repeats}}},
                      {"samples", r.samples}, {"texels_per_sample", texels_per_sample}, {"preview", w.preview},
                      {"blocks_per_sm", w.blocks_per_sm}, {"skipping", w.skipping}, {"sparse", w.sparse}});
    }
    return 0;
}

}  // namespace iris
