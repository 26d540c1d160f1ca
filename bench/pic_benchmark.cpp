#include "bench/pic_benchmark.h"

#include <mpi.h>

#include <cstdio>
#include <vector>

#include "bench/results.h"
#include "core/error.h"
#include "sim/config.h"
#include "sim/simulation.h"

namespace iris {

namespace {

struct Load {
    const char* name;
    const char* scenario;
    Int3 cells;
    int ppc;
};

}  // namespace

int pic_benchmark(Backend backend, const std::string& which, int steps) {
    // KHI as in PIConGPU's benchmark (TSC, 25 ppc, electrons and ions both pushed); LWFA-like:
    // 2 electrons per cell (immobile ions), laser on, plasma from the first cell. GPU sizes fill
    // an 80 GB card to about a fifth (KHI: 420 M particles).
    std::vector<Load> loads;
    if (which == "smoke") {
        loads = {{"khi-like", "khi", {32, 32, 8}, 25}, {"lwfa-like", "lwfa", {32, 128, 32}, 2}};
    } else {
        if (which == "khi" || which == "all") loads.push_back({"khi-like", "khi", {256, 256, 128}, 25});
        if (which == "lwfa" || which == "all") loads.push_back({"lwfa-like", "lwfa", {256, 1024, 256}, 2});
        if (loads.empty()) throw Error("--set: '" + which + "' (expected khi, lwfa, all or smoke)");
    }
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (rank == 0)
        std::printf("# iris-bench pic on %s (%s backend), %d ranks, %d timed steps after 3 warm-up steps, FP32, TSC, Esirkepov\n",
                    device_name(backend).c_str(), backend_name(backend), size, steps);
    if (rank == 0)
        std::printf("%-10s %-14s %13s %5s %14s %14s %12s\n", "load", "grid", "particles", "ppc", "ns/particle", "cells/s",
                    "ms/step");
    for (const Load& load : loads) {
        sim::SimConfig c;
        sim::apply_scenario_defaults(load.scenario, c);
        c.cells = load.cells;
        c.ppc = load.ppc;
        c.backend = backend;
        c.quiet = true;
        c.shape = 2;
        c.decomposition = {1, size, 1};
        if (std::string(load.scenario) == "lwfa") {
            c.plasma_start = 0;
            c.plasma_ramp = 0;
        }
        sim::finish_config(c, size);
        sim::Simulation s(c, MPI_COMM_WORLD);
        for (int n = 0; n < 3; ++n) s.step();
        synchronize(backend);
        s.set_timing(true);
        // Per step, so that the spread is known: each phase's time of the slowest rank.
        std::vector<double> particle_step(steps), field_step(steps);
        for (int n = 0; n < steps; ++n) {
            sim::StepTimings before = s.timings();
            s.step();
            particle_step[n] = s.timings().particles_ms - before.particles_ms;
            field_step[n] = s.timings().fields_ms - before.fields_ms;
        }
        MPI_Allreduce(MPI_IN_PLACE, particle_step.data(), steps, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        MPI_Allreduce(MPI_IN_PLACE, field_step.data(), steps, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        double pushed = 0;
        for (auto& sp : s.species())
            if (sp->pushed()) pushed += double(sp->count());
        pushed = s.domain().sum(pushed);
        double cells = double(c.cells.x) * c.cells.y * c.cells.z;
        std::vector<double> ns(steps), cells_per_s(steps), total(steps);
        for (int n = 0; n < steps; ++n) {
            // ns per particle-step of one rank's share, as PIConGPU counts it (GPU time per particle).
            ns[n] = particle_step[n] * 1e6 / pushed * size;
            cells_per_s[n] = cells / (field_step[n] * 1e-3);
            total[n] = particle_step[n] + field_step[n];
        }
        Spread ns_spread = spread(ns), cells_spread = spread(cells_per_s), step_spread = spread(total);
        if (rank == 0) {
            char grid[32];
            std::snprintf(grid, sizeof grid, "%dx%dx%d", c.cells.x, c.cells.y, c.cells.z);
            std::printf("%-10s %-14s %13.0f %5d %14.4f %14.4g %12.3f\n", load.name, grid, pushed, load.ppc,
                        ns_spread.median, cells_spread.median, step_spread.median);
            write_result({{"part", "pic"}, {"load", load.name}, {"grid", {c.cells.x, c.cells.y, c.cells.z}},
                          {"particles", pushed}, {"ppc", load.ppc}, {"ranks", size}, {"backend", backend_name(backend)},
                          {"device", device_name(backend)}, {"repeats", steps}, {"warmup", 3},
                          {"ns_per_particle_step", to_json(ns_spread)}, {"field_cells_per_s", to_json(cells_spread)},
                          {"step_ms", to_json(step_spread)}});
        }
    }
    return 0;
}

}  // namespace iris
