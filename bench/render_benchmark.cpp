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

#include "core/camera.h"
#include "core/error.h"
#include "io/synthetic.h"
#include "render/raycast.h"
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

// The thesis's view: an oblique bird's-eye view that fills the screen with the volume (the worst
// case: almost every ray crosses it). The corners reach well past the border so that the box covers (nearly) all of it.
CameraSpec filling_camera(Grid grid, int width, int height) {
    CameraSpec c = default_camera(grid, width, height);
    return framing_camera(grid, c.position - c.focus, c.up, width, height, 1.7f, c.fov_y_deg);
}

std::string source_json(char name, bool sparse) {
    // J: nearest reconstruction (the thesis's J-field source), E: trilinear (its E-field source).
    // Red-Green with the default opacity curve, as in chapter 7.
    std::string tf = sparse ? R"({"colormap": "red-green", "opacity": {"points": [[0, 0], [0.3, 0], [1, 0.5]]}})"
                            : R"({"colormap": "red-green"})";
    if (name == 'J')
        return R"({"name": "J", "expression": "length", "interpolation": "nearest", "transfer_function": )" + tf + "}";
    return R"({"name": "E", "expression": "length", "interpolation": "trilinear", "transfer_function": )" + tf + "}";
}

double count_samples(const Scene& scene, Grid grid) {
    // Samples per ray = the clipped interval over the step, for every pixel (host, same geometry code).
    RenderParams p;
    p.camera = make_camera_frame(scene.camera, scene.width, scene.height);
    p.grid = grid;
    p.clip_cells = {scene.clip.min * to_vec3(grid.cells), scene.clip.max * to_vec3(grid.cells)};
    double dt = scene.step * min_component(grid.spacing), total = 0;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            Ray ray = camera_ray(p.camera, x, y);
            Vec3 e_origin = (ray.origin - grid.origin) / grid.spacing;
            Vec3 e_direction = ray.direction / grid.spacing;
            Vec3 inverse{1 / e_direction.x, 1 / e_direction.y, 1 / e_direction.z};
            Interval i = clipped_interval(p, e_origin, inverse, ray);
            if (i.t_far > i.t_near) total += (i.t_far - i.t_near) / dt;
        }
    return total;
}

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
    std::string list;
    for (size_t i = 0; i < w.sources.size(); ++i)
        if (w.sources[i] != '+') list += (list.empty() ? "" : ",") + source_json(w.sources[i], w.sparse);
    Scene scene = parse_scene("{\"sources\": [" + list + "]}");
    if (w.sources == "E+E") scene.sources[1].interpolation = Interpolation::trilinear;
    scene.width = w.width;
    scene.height = w.height;
    scene.weight_a = 0.5f;
    scene.camera = filling_camera(grid, w.width, w.height);
    scene.camera_set = true;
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
    std::sort(ms.begin(), ms.end());
    Result r;
    r.median = ms[ms.size() / 2];
    r.low = ms.front();
    r.high = ms.back();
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
                     bool compare_options) {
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
    if (all || which == "7.1") {
        int sizes[][2] = {{512, 512}, {1024, 1024}, {1280, 1024}, {1600, 1200}, {1920, 1200}, {2560, 1600}, {3840, 2160}};
        for (auto& s : sizes) add("7.1", {64, 128, 128}, s[0], s[1], "J");
        for (auto& s : sizes) add("7.1", {64, 128, 128}, s[0], s[1], "E");
    }
    if (all || which == "7.2") {
        Int3 grids[] = {{256, 256, 256}, {256, 512, 256}, {256, 1024, 256}, {512, 1024, 256}};
        for (Int3 g : grids) add("7.2", g, 512, 512, "J+E");
    }
    if (all || which == "target") {
        add("target", {256, 1024, 256}, 1920, 1080, "E+E");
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
    }
    return 0;
}

}  // namespace iris
