// iris-render: offline rendering of raw volumes (shared/spec/SPEC.md §6).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "composite/serial.h"
#include "core/error.h"
#include "core/scene.h"
#include "io/synthetic.h"
#include "io/volume_io.h"

using namespace iris;

namespace {

const char* kUsage = R"(usage: iris-render (--volume NAME=FILE.raw ... --dims NX NY NZ | --example wake|blobs [--dims NX NY NZ])
                   --scene SCENE.json --out IMAGE.pfm|IMAGE.png
                   [--spacing DX DY DZ] [--origin X Y Z] [--decomposition PX PY PZ]
                   [--backend cpu|cuda] [--preview FACTOR] [--timings]
Renders a volume offline. Raw files are float32 little-endian, x fastest: NX*NY*NZ scalars or
3-vectors (told apart by size). Scene sources name the volumes. Without mpirun, a decomposition
renders the bricks one after another, each from its own part of the files, and blends them.
--example makes a built-in volume (wake: fields E, J, density; blobs: density).
--backend defaults to cuda when a GPU is present. --preview F renders at 1/F resolution and F x step.
--timings prints one JSON line of phase times (milliseconds).)";

struct Options {
    std::vector<std::pair<std::string, std::string>> volumes;
    std::string example;
    Int3 dims{0, 0, 0};
    bool dims_given = false;
    Vec3 spacing{1, 1, 1}, origin{0, 0, 0};
    std::string scene_path, out_path;
    Int3 decomposition{1, 1, 1};
    std::string backend;
    int preview = 1;
    bool timings = false;
};

float parse_number(const std::string& flag, const char* text) {
    char* end = nullptr;
    float v = std::strtof(text, &end);
    if (!text[0] || *end || !std::isfinite(v)) throw Error(flag + ": '" + text + "' is not a finite number");
    return v;
}

int parse_integer(const std::string& flag, const char* text, int min) {
    char* end = nullptr;
    long v = std::strtol(text, &end, 10);
    if (!text[0] || *end || v < min || v > 1 << 20)
        throw Error(flag + ": '" + text + "' is not an integer >= " + std::to_string(min));
    return int(v);
}

Options parse_options(int argc, char** argv) {
    Options o;
    auto need = [&](int i, int count, const std::string& flag) {
        if (i + count >= argc) throw Error(flag + ": needs " + std::to_string(count) + " value(s)");
    };
    for (int i = 1; i < argc; ++i) {
        std::string flag = argv[i];
        if (flag == "--help" || flag == "-h") {
            std::cout << kUsage << "\n";
            std::exit(0);
        } else if (flag == "--volume") {
            need(i, 1, flag);
            std::string v = argv[++i];
            size_t eq = v.find('=');
            if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
                throw Error("--volume: expected NAME=FILE.raw, got '" + v + "'");
            o.volumes.emplace_back(v.substr(0, eq), v.substr(eq + 1));
        } else if (flag == "--example") {
            need(i, 1, flag);
            o.example = argv[++i];
            example_fields(o.example);  // validates the name
        } else if (flag == "--dims" || flag == "--decomposition") {
            need(i, 3, flag);
            Int3 v;
            for (int a = 0; a < 3; ++a) v[a] = parse_integer(flag, argv[++i], 1);
            if (flag == "--dims") {
                o.dims = v;
                o.dims_given = true;
            } else {
                o.decomposition = v;
            }
        } else if (flag == "--spacing" || flag == "--origin") {
            need(i, 3, flag);
            Vec3 v;
            for (int a = 0; a < 3; ++a) v[a] = parse_number(flag, argv[++i]);
            if (flag == "--spacing") {
                if (!(v.x > 0 && v.y > 0 && v.z > 0)) throw Error("--spacing: values must be positive");
                o.spacing = v;
            } else {
                o.origin = v;
            }
        } else if (flag == "--scene") {
            need(i, 1, flag);
            o.scene_path = argv[++i];
        } else if (flag == "--out") {
            need(i, 1, flag);
            o.out_path = argv[++i];
        } else if (flag == "--backend") {
            need(i, 1, flag);
            o.backend = argv[++i];
        } else if (flag == "--preview") {
            need(i, 1, flag);
            o.preview = parse_integer(flag, argv[++i], 1);
        } else if (flag == "--timings") {
            o.timings = true;
        } else {
            throw Error("unknown option '" + flag + "' (see --help)");
        }
    }
    if (o.volumes.empty() && o.example.empty()) throw Error("no volume: give --volume NAME=FILE.raw or --example");
    if (!o.volumes.empty() && !o.example.empty()) throw Error("--volume and --example exclude each other");
    if (!o.volumes.empty() && !o.dims_given) throw Error("--dims NX NY NZ is required with --volume");
    if (!o.dims_given) o.dims = {64, 128, 64};
    if (o.scene_path.empty()) throw Error("--scene SCENE.json is required");
    if (o.out_path.empty()) throw Error("--out IMAGE.pfm|IMAGE.png is required");
    auto ends_with = [&](const std::string& s) {
        return o.out_path.size() >= s.size() && o.out_path.compare(o.out_path.size() - s.size(), s.size(), s) == 0;
    };
    if (!ends_with(".pfm") && !ends_with(".png")) throw Error("--out: '" + o.out_path + "' must end in .pfm or .png");
    for (int a = 0; a < 3; ++a)
        if (o.decomposition[a] > o.dims[a]) throw Error("--decomposition: more bricks than cells along an axis");
    return o;
}

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

int run(int argc, char** argv) {
    using Clock = std::chrono::steady_clock;
    auto t_start = Clock::now();
    Options o = parse_options(argc, argv);
    Scene scene;
    try {
        scene = parse_scene(read_text(o.scene_path));
    } catch (const Error& e) {
        throw Error(o.scene_path + ": " + e.what());
    }
    Backend backend = o.backend.empty() ? (cuda_available() ? Backend::cuda : Backend::cpu) : parse_backend(o.backend);

    Grid grid{o.dims, o.spacing, o.origin};
    if (!scene.camera_set) {
        scene.camera = default_camera(grid, scene.width, scene.height, scene.camera.fov_y_deg);
        scene.camera_set = true;
    }
    // Check every file's size once up front, so a bad file is named before any work.
    std::vector<int> components;
    for (auto& [name, path] : o.volumes) {
        components.push_back(read_raw_region(path, o.dims, {0, 0, 0}, {1, 1, 1}).components);
    }
    std::vector<std::vector<float>> examples;
    if (!o.example.empty())
        for (const std::string& name : example_fields(o.example)) examples.push_back(make_example(o.example, name, o.dims));
    BrickLoader load = [&](Int3 lo, Int3 extent) {
        std::vector<BrickField> fields;
        if (!o.example.empty()) {
            for (size_t e = 0; e < examples.size(); ++e) {
                const std::string name = example_fields(o.example)[e];
                const std::vector<float>& whole = examples[e];
                int c = example_components(o.example, name);
                BrickField f{name, c, {}};
                f.values.resize(size_t(extent.x) * extent.y * extent.z * c);
                for (int k = 0; k < extent.z; ++k)
                    for (int j = 0; j < extent.y; ++j)
                        for (int i = 0; i < extent.x * c; ++i)
                            f.values[i + size_t(extent.x) * c * (j + size_t(extent.y) * k)] =
                                whole[size_t(lo.x) * c + i +
                                      size_t(o.dims.x) * c * ((lo.y + j) + size_t(o.dims.y) * (lo.z + k))];
                fields.push_back(std::move(f));
            }
        }
        for (auto& [name, path] : o.volumes) {
            RawVolume v = read_raw_region(path, o.dims, lo, extent);
            fields.push_back({name, v.components, std::move(v.values)});
        }
        return fields;
    };
    RenderOptions options;
    options.preview_factor = o.preview;
    SerialTimings timings;
    LocalImage image = render_serial(backend, grid, Decomposition{o.decomposition}, load, scene, options, &timings);
    RgbImage frame = finish_image(image, scene);
    auto t_write = Clock::now();
    if (o.out_path.size() >= 4 && o.out_path.substr(o.out_path.size() - 4) == ".pfm")
        write_pfm(o.out_path, frame.width, frame.height, frame.pixels);
    else
        write_png(o.out_path, frame.width, frame.height, frame.pixels);
    auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    if (o.timings) {
        std::printf(
            "{\"backend\":\"%s\",\"device\":\"%s\",\"width\":%d,\"height\":%d,\"bricks\":%d,\"load_ms\":%.3f,"
            "\"prepare_ms\":%.3f,\"tables_ms\":%.3f,\"raycast_ms\":%.3f,\"readback_ms\":%.3f,\"composite_ms\":%.3f,"
            "\"write_ms\":%.3f,\"total_ms\":%.3f}\n",
            backend_name(backend), device_name(backend).c_str(), image.width, image.height,
            o.decomposition.x * o.decomposition.y * o.decomposition.z, timings.load_ms, timings.render.prepare_ms,
            timings.render.tables_ms, timings.render.raycast_ms, timings.render.readback_ms, timings.composite_ms,
            ms(t_write, Clock::now()), ms(t_start, Clock::now()));
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "iris-render: %s\n", e.what());
        return 2;
    }
}
