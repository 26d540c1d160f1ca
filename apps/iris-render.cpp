// iris-render: offline rendering of raw volumes and openPMD meshes (docs/RENDERING.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <mpi.h>

#include "composite/distributed.h"
#include "composite/serial.h"
#include "core/error.h"
#include "core/scene.h"
#include "io/openpmd.h"
#include "io/synthetic.h"
#include "io/volume_io.h"

using namespace iris;

namespace {

const char* kUsage = R"(usage: iris-render (--volume NAME=FILE.raw ... --dims NX NY NZ | --example wake|blobs [--dims NX NY NZ] |
                    --openpmd FILE.h5)
                   --scene SCENE.json --out IMAGE.pfm|IMAGE.png
                   [--spacing DX DY DZ] [--origin X Y Z] [--decomposition PX PY PZ]
                   [--compositor direct-send|binary-swap|radix-k|auto] [--radix-k K]
                   [--pixel-format float32|float16] [--backend cpu|cuda] [--preview FACTOR] [--timings]
Renders a volume offline. Raw files are float32 little-endian, x fastest: NX*NY*NZ scalars or
3-vectors (told apart by size). Scene sources name the volumes. Under mpirun -np P with
PX*PY*PZ = P every rank reads only its brick and guards, renders it, and the composite lands on
rank 0 (radix-k's k: --radix-k, default 4). Without mpirun, a decomposition renders the bricks one
after another, each from its own part of the files, and blends them.
--example makes a built-in volume (wake: fields E, J, density; blobs: density).
--openpmd reads the mesh records the scene's sources name (e.g. "B" with expression "length") from an
openPMD file of one iteration, in SI (values times unitSI); the grid's cells, spacing and offset come
from the file.
--backend defaults to cuda when a GPU is present. --preview F renders at 1/F resolution and F x step.
--timings prints one JSON line of phase times (milliseconds).)";

struct Options {
    std::vector<std::pair<std::string, std::string>> volumes;
    std::string example;
    std::string openpmd;  // an openPMD file: its records as the volumes, its grid as the grid
    bool grid_given = false;  // --spacing or --origin
    Int3 dims{0, 0, 0};
    bool dims_given = false;
    Vec3 spacing{1, 1, 1}, origin{0, 0, 0};
    std::string scene_path, out_path;
    Int3 decomposition{1, 1, 1};
    std::string backend;
    int preview = 1;
    bool timings = false;
    bool help = false;
    Strategy compositor = Strategy::automatic;
    int radix = 4;
    PixelFormat pixel_format = PixelFormat::float32;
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

void check_decomposition(const Options& o) {
    for (int a = 0; a < 3; ++a)
        if (o.decomposition[a] > o.dims[a]) throw Error("--decomposition: more bricks than cells along an axis");
}

Options parse_options(int argc, char** argv) {
    Options o;
    auto need = [&](int i, int count, const std::string& flag) {
        if (i + count >= argc) throw Error(flag + ": needs " + std::to_string(count) + " value(s)");
    };
    for (int i = 1; i < argc; ++i) {
        std::string flag = argv[i];
        if (flag == "--help" || flag == "-h") {
            o.help = true;
            return o;
        } else if (flag == "--volume") {
            need(i, 1, flag);
            std::string v = argv[++i];
            size_t eq = v.find('=');
            if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
                throw Error("--volume: expected NAME=FILE.raw, got '" + v + "'");
            o.volumes.emplace_back(v.substr(0, eq), v.substr(eq + 1));
        } else if (flag == "--openpmd") {
            need(i, 1, flag);
            o.openpmd = argv[++i];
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
            o.grid_given = true;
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
        } else if (flag == "--compositor") {
            need(i, 1, flag);
            o.compositor = parse_strategy(argv[++i]);
        } else if (flag == "--radix-k") {
            need(i, 1, flag);
            o.radix = parse_integer(flag, argv[++i], 2);
        } else if (flag == "--pixel-format") {
            need(i, 1, flag);
            std::string f = argv[++i];
            if (f == "float32") o.pixel_format = PixelFormat::float32;
            else if (f == "float16") o.pixel_format = PixelFormat::float16;
            else throw Error("--pixel-format: '" + f + "' (expected float32 or float16)");
        } else if (flag == "--timings") {
            o.timings = true;
        } else {
            throw Error("unknown option '" + flag + "' (see --help)");
        }
    }
    if (o.volumes.empty() && o.example.empty() && o.openpmd.empty())
        throw Error("no volume: give --volume NAME=FILE.raw, --example or --openpmd FILE.h5");
    if (int(!o.volumes.empty()) + int(!o.example.empty()) + int(!o.openpmd.empty()) > 1)
        throw Error("--volume, --example and --openpmd exclude each other");
    if (!o.openpmd.empty() && (o.dims_given || o.grid_given))
        throw Error("--openpmd: the grid (--dims, --spacing, --origin) comes from the file");
    if (!o.volumes.empty() && !o.dims_given) throw Error("--dims NX NY NZ is required with --volume");
    if (!o.dims_given) o.dims = {64, 128, 64};
    if (o.scene_path.empty()) throw Error("--scene SCENE.json is required");
    if (o.out_path.empty()) throw Error("--out IMAGE.pfm|IMAGE.png is required");
    auto ends_with = [&](const std::string& s) {
        return o.out_path.size() >= s.size() && o.out_path.compare(o.out_path.size() - s.size(), s.size(), s) == 0;
    };
    if (!ends_with(".pfm") && !ends_with(".png")) throw Error("--out: '" + o.out_path + "' must end in .pfm or .png");
    if (o.openpmd.empty()) check_decomposition(o);
    return o;
}

// The records of an openPMD file that the scene's sources name, all on one grid; the grid goes into
// the options. Every rank reads them whole (a brick's hyperslab alone is still to do).
std::map<std::string, OpenPMDMeshData> read_openpmd_sources(Options& o, const Scene& scene) {
    std::map<std::string, OpenPMDMeshData> records;
    for (const SourceSpec& s : scene.sources) {
        if (records.count(s.name)) continue;
        OpenPMDMeshData mesh = read_openpmd_mesh(o.openpmd, s.name);
        if (!records.empty()) {
            const Int3 c = records.begin()->second.cells;
            if (mesh.cells.x != c.x || mesh.cells.y != c.y || mesh.cells.z != c.z)
                throw Error(o.openpmd + ": records '" + records.begin()->first + "' and '" + s.name + "' have different grids");
        }
        records.emplace(s.name, std::move(mesh));
    }
    if (records.empty()) throw Error(o.scene_path + ": --openpmd needs the scene to name a record in \"sources\"");
    const OpenPMDMeshData& first = records.begin()->second;
    const std::array<double, 3> spacing = xyz_order(first, first.grid_spacing), offset = xyz_order(first, first.grid_global_offset);
    o.dims = first.cells;
    for (int a = 0; a < 3; ++a) {
        o.spacing[a] = float(spacing[size_t(a)] * first.grid_unit_si);
        o.origin[a] = float(offset[size_t(a)] * first.grid_unit_si);
        if (!(o.spacing[a] > 0)) throw Error(o.openpmd + ": gridSpacing must be positive");
    }
    check_decomposition(o);
    return records;
}

// Cells [lo, lo + extent) of a record, in SI, its components interleaved (as a raw 3-vector file).
BrickField openpmd_region(const std::string& name, const OpenPMDMeshData& mesh, Int3 lo, Int3 extent) {
    BrickField f{name, int(mesh.components.size()), {}};
    f.values.resize(size_t(extent.x) * extent.y * extent.z * size_t(f.components));
    size_t n = 0;
    for (int k = lo.z; k < lo.z + extent.z; ++k)
        for (int j = lo.y; j < lo.y + extent.y; ++j)
            for (int i = lo.x; i < lo.x + extent.x; ++i) {
                const size_t cell = size_t(i) + size_t(mesh.cells.x) * (size_t(j) + size_t(mesh.cells.y) * size_t(k));
                for (const OpenPMDComponent& c : mesh.components) f.values[n++] = float(c.values[cell] * c.unit_si);
            }
    return f;
}

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

// Thrown on ranks that stop because another rank failed and has said why.
struct StoppedElsewhere {};

// A collective point: if any rank failed, the lowest failing rank prints its message and all stop.
void agree(MPI_Comm comm, const std::string& error) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    int first = error.empty() ? size : rank;
    MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm);
    if (first == size) return;
    if (first == rank) throw Error(error);
    throw StoppedElsewhere{};
}

template <typename Step>
void collectively(MPI_Comm comm, Step step) {
    std::string error;
    try {
        step();
    } catch (const std::exception& e) {
        error = e.what();
        if (error.empty()) error = "unknown error";
    }
    agree(comm, error);
}

int run(int argc, char** argv) {
    using Clock = std::chrono::steady_clock;
    auto t_start = Clock::now();
    MPI_Comm comm = MPI_COMM_WORLD;
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    Options o;
    Scene scene;
    std::map<std::string, OpenPMDMeshData> records;
    Backend backend = Backend::cpu;
    // Every rank parses the same arguments; only rank 0 speaks for them.
    collectively(comm, [&] {
        o = parse_options(argc, argv);
        if (o.help) return;
        try {
            scene = parse_scene(read_text(o.scene_path));
        } catch (const Error& e) {
            throw Error(o.scene_path + ": " + e.what());
        }
        backend = o.backend.empty() ? (cuda_available() ? Backend::cuda : Backend::cpu) : parse_backend(o.backend);
        if (size > 1 && o.decomposition.x * o.decomposition.y * o.decomposition.z != size)
            throw Error("--decomposition " + std::to_string(o.decomposition.x) + " " + std::to_string(o.decomposition.y) +
                        " " + std::to_string(o.decomposition.z) + " has " +
                        std::to_string(o.decomposition.x * o.decomposition.y * o.decomposition.z) + " bricks, but " +
                        std::to_string(size) + " ranks run");
        // Every file's size once up front, so a bad file is named before any work.
        for (auto& [name, path] : o.volumes) read_raw_region(path, o.dims, {0, 0, 0}, {1, 1, 1});
        if (!o.openpmd.empty()) records = read_openpmd_sources(o, scene);
    });

    if (o.help) {
        if (rank == 0) std::cout << kUsage << "\n";
        return 0;
    }
    Grid grid{o.dims, o.spacing, o.origin};
    if (!scene.camera_set) {
        scene.camera = default_camera(grid, scene.width, scene.height, scene.camera.fov_y_deg);
        scene.camera_set = true;
    }
    BrickLoader load = [&](Int3 lo, Int3 extent) {
        std::vector<BrickField> fields;
        if (!o.example.empty())
            for (const std::string& name : example_fields(o.example)) {
                BrickField f{name, example_components(o.example, name), {}};
                f.values.resize(size_t(extent.x) * extent.y * extent.z * f.components);
                fill_example(Backend::cpu, o.example, name, o.dims, lo, extent, f.values.data());
                fields.push_back(std::move(f));
            }
        for (auto& [name, path] : o.volumes) {
            RawVolume v = read_raw_region(path, o.dims, lo, extent);
            fields.push_back({name, v.components, std::move(v.values)});
        }
        for (auto& [name, mesh] : records) fields.push_back(openpmd_region(name, mesh, lo, extent));
        return fields;
    };
    RenderOptions options;
    options.preview_factor = o.preview;
    CompositeOptions composite_options;
    composite_options.strategy = o.compositor;
    composite_options.radix = o.radix;
    composite_options.format = o.pixel_format;

    LocalImage image;
    double load_ms = 0, composite_ms = 0;
    RenderTimings render;
    CompositeStats composite_stats;
    if (size == 1) {
        SerialTimings timings;
        image = render_serial(backend, grid, Decomposition{o.decomposition}, load, scene, options, &timings);
        load_ms = timings.load_ms;
        render = timings.render;
        composite_ms = timings.composite_ms;
    } else {
        // This rank's brick and its guards only.
        Decomposition decomposition{o.decomposition};
        Renderer renderer(backend);
        std::vector<Buffer<float>> memory;
        collectively(comm, [&] {
            auto t = Clock::now();
            Brick brick = brick_of(grid, decomposition, rank);
            renderer.set_domain(grid, brick);
            Int3 lo, extent;
            guarded_region(grid, brick, required_guard(scene, options), lo, extent);
            for (BrickField& field : load(lo, extent)) {
                memory.emplace_back(backend, std::max<size_t>(field.values.size(), 1));
                memory.back().upload(field.values.data(), field.values.size());
                renderer.set_field(field.name, brick_field_view(memory.back().data(), field.components, lo, extent));
            }
            load_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
        });
        FrameStats frame;
        collectively(comm, [&] {
            image = render_distributed(comm, renderer, grid, decomposition, scene, options, composite_options, &frame);
        });
        render = frame.render;
        render.raycast_ms = frame.render_max_ms;
        composite_stats = frame.composite;
        composite_ms = composite_stats.exchange_ms + composite_stats.gather_ms;
        long long bytes = composite_stats.bytes_sent;
        MPI_Allreduce(MPI_IN_PLACE, &bytes, 1, MPI_LONG_LONG, MPI_SUM, comm);
        composite_stats.bytes_sent = bytes;
    }
    if (rank != 0) return 0;
    RgbImage frame = finish_image(image, scene);
    auto t_write = Clock::now();
    if (o.out_path.size() >= 4 && o.out_path.substr(o.out_path.size() - 4) == ".pfm")
        write_pfm(o.out_path, frame.width, frame.height, frame.pixels);
    else
        write_png(o.out_path, frame.width, frame.height, frame.pixels);
    auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    if (o.timings) {
        std::printf(
            "{\"backend\":\"%s\",\"device\":\"%s\",\"ranks\":%d,\"width\":%d,\"height\":%d,\"bricks\":%d,"
            "\"compositor\":\"%s\",\"load_ms\":%.3f,\"prepare_ms\":%.3f,\"tables_ms\":%.3f,\"raycast_ms\":%.3f,"
            "\"readback_ms\":%.3f,\"composite_ms\":%.3f,\"composite_bytes\":%lld,\"write_ms\":%.3f,\"total_ms\":%.3f}\n",
            backend_name(backend), device_name(backend).c_str(), size, image.width, image.height,
            o.decomposition.x * o.decomposition.y * o.decomposition.z,
            size > 1 ? strategy_name(composite_stats.strategy) : "serial", load_ms, render.prepare_ms, render.tables_ms,
            render.raycast_ms, render.readback_ms, composite_ms, composite_stats.bytes_sent, ms(t_write, Clock::now()),
            ms(t_start, Clock::now()));
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int code = 0;
    try {
        code = run(argc, argv);
    } catch (const StoppedElsewhere&) {
        code = 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "iris-render: %s\n", e.what());
        code = 2;
    }
    MPI_Finalize();
    return code;
}
