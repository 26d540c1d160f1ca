// iris-bench: performance measurements (never timed tests). See docs/PERFORMANCE.md.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <mpi.h>

#include "bench/composite_benchmark.h"
#include "bench/pic_benchmark.h"
#include "bench/render_benchmark.h"
#include "core/error.h"

using namespace iris;

namespace {

const char* kUsage = R"(usage: iris-bench render [--set 7.1|7.2|target|all|smoke] [--repeat N]
                         [--backend cpu|cuda] [--sampling auto|direct|derived|texture] [--options-too]
       mpirun -np P iris-bench composite [--repeat N] [--dense] [--float16] [--finished]
                                         [--resident [--backend B]]
       [mpirun -np P] iris-bench pic [--set khi|lwfa|all|smoke] [--repeat STEPS] [--backend cpu|cuda]
Times the ray caster on built-in laser-wakefield-like data made on the device, in the thesis's
chapter 7 view (an oblique bird's-eye view filling the screen, Red-Green, default opacity):
  7.1     image sizes 512x512 .. 3840x2160 on a 64x128x128 brick, J (nearest) and E (trilinear)
  7.2     grids 256^3 .. 512x1024x256 at 512x512, J and E together
  target  1920x1080 of a 256x1024x256 grid with two trilinear sources; with --options-too also
          its preview frames (factor 2, 4) and a sparse transfer function with and without
          empty-space skipping
Prints median, min and max ms per frame over N frames (default 20) after 3 warm-up frames.
composite times direct-send, binary-swap and radix-k (k=4) on 1024x1024, 1600x1200, 1920x1080 and
4096x4096 RGBA float images (sparse brick rectangles unless --dense) and the bytes each rank sends;
--resident composites the images where they lie (the GPU's memory with --backend cuda, the default
when a GPU is present); --finished gathers the finished 8-bit frame (each rank finishes its region
over the background, as the in situ plugin does) instead of float RGBA.
pic times the simulation (KHI-like: TSC, 25 ppc; LWFA-like: 2 ppc, laser): ns per particle and step
(push, gather, deposit, migration), field-solver cells per second, ms per step.)";

int run(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::puts(kUsage);
        return argc < 2 ? 2 : 0;
    }
    std::string command = argv[1];
    if (command != "render" && command != "composite" && command != "pic")
        throw Error("unknown benchmark '" + command + "' (expected render, composite or pic)");
    bool dense = false, half = false, resident = false, finished = false;
    std::string set = "all", sampling = "auto", backend_text;
    int repeat = 20;
    bool options_too = false;
    for (int i = 2; i < argc; ++i) {
        std::string flag = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw Error(flag + ": needs a value");
            return argv[++i];
        };
        if (flag == "--set") set = value();
        else if (flag == "--sampling") sampling = value();
        else if (flag == "--backend") backend_text = value();
        else if (flag == "--options-too") options_too = true;
        else if (flag == "--dense") dense = true;
        else if (flag == "--float16") half = true;
        else if (flag == "--resident") resident = true;
        else if (flag == "--finished") finished = true;
        else if (flag == "--repeat") {
            std::string v = value();
            char* end = nullptr;
            long n = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end || n < 1 || n > 100000) throw Error("--repeat: '" + v + "' is not a positive integer");
            repeat = int(n);
        } else if (flag == "--help") {
            std::puts(kUsage);
            return 0;
        } else {
            throw Error("unknown option '" + flag + "' (see --help)");
        }
    }
    Backend backend = backend_text.empty() ? (cuda_available() ? Backend::cuda : Backend::cpu) : parse_backend(backend_text);
    if (command == "composite") return composite_benchmark(repeat, dense, half, resident, finished, backend);
    if (command == "pic") return pic_benchmark(backend, set == "all" ? "all" : set, repeat);
    return render_benchmark(backend, set, repeat, sampling, options_too);
}

}  // namespace

int main(int argc, char** argv) {
    // Only the compositing and simulation benchmarks need MPI; the render benchmark runs where no MPI runtime is.
    bool mpi = argc > 1 && (std::strcmp(argv[1], "composite") == 0 || std::strcmp(argv[1], "pic") == 0);
    if (mpi) MPI_Init(&argc, &argv);
    int code = 0;
    try {
        code = run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "iris-bench: %s\n", e.what());
        code = 2;
    }
    if (mpi) MPI_Finalize();
    return code;
}
