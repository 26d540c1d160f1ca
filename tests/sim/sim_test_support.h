// Helpers of the simulation tests: configurations on the test backend, field snapshots, fits.
#pragma once

#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/config.h"
#include "sim/simulation.h"

namespace iris::sim::test {

Backend backend();  // IRIS_TEST_BACKEND
bool large();       // IRIS_SIM_TEST_LARGE=1: the device-sized variants

inline int mpi_size() {
    int n = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &n);
    return n;
}
inline int mpi_rank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

// A scenario's defaults on the test backend, quiet, with the given grid; finished for `ranks`.
inline SimConfig scenario_config(const std::string& scenario, Int3 cells) {
    SimConfig c;
    apply_scenario_defaults(scenario, c);
    c.cells = cells;
    c.backend = backend();
    c.quiet = true;
    return c;
}

// The owned part of one component of a 3-component array, on the host, x fastest.
inline std::vector<float> owned_component(Simulation& sim, const Buffer<float>& f, int component) {
    const Layout& l = sim.fields().layout;
    std::vector<float> all(f.size());
    f.download(all.data(), all.size());
    std::vector<float> out;
    out.reserve(size_t(l.owned_volume()));
    for (int64_t n = 0; n < l.owned_volume(); ++n) out.push_back(all[size_t(component * l.volume() + l.owned_index(n))]);
    return out;
}

// The whole global grid of one component on rank 0 of the simulation's communicator (empty elsewhere).
inline std::vector<float> gather_component(Simulation& sim, const Buffer<float>& f, int component) {
    const Layout& l = sim.fields().layout;
    MPI_Comm comm = sim.domain().comm();
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    std::vector<float> mine = owned_component(sim, f, component);
    int box[6] = {l.lo.x, l.lo.y, l.lo.z, l.cells.x, l.cells.y, l.cells.z};
    std::vector<int> boxes(size_t(6 * size));
    MPI_Gather(box, 6, MPI_INT, boxes.data(), 6, MPI_INT, 0, comm);
    int count = int(mine.size());
    std::vector<int> counts(static_cast<size_t>(size)), offsets(static_cast<size_t>(size));
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
    int total = 0;
    for (int r = 0; r < size; ++r) offsets[size_t(r)] = total, total += counts[size_t(r)];
    std::vector<float> all(size_t(rank == 0 ? total : 0));
    MPI_Gatherv(mine.data(), count, MPI_FLOAT, all.data(), counts.data(), offsets.data(), MPI_FLOAT, 0, comm);
    if (rank != 0) return {};
    Int3 g = sim.config().cells;
    std::vector<float> global(size_t(g.x) * g.y * g.z);
    for (int r = 0; r < size; ++r) {
        const int* b = &boxes[size_t(6 * r)];
        size_t at = size_t(offsets[size_t(r)]);
        for (int k = 0; k < b[5]; ++k)
            for (int j = 0; j < b[4]; ++j)
                for (int i = 0; i < b[3]; ++i)
                    global[size_t(b[0] + i) + size_t(g.x) * (size_t(b[1] + j) + size_t(g.y) * size_t(b[2] + k))] = all[at++];
    }
    return global;
}

// Least-squares slope of y over x.
inline double slope(const std::vector<double>& x, const std::vector<double>& y) {
    double n = double(x.size()), sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        sx += x[i];
        sy += y[i];
        sxx += x[i] * x[i];
        sxy += x[i] * y[i];
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// The growth rate of an energy series E(t) (rate of ln E / 2 = the field's rate) fitted where
// E lies between `low` and `high` times its maximum, before the maximum.
inline double field_growth_rate(const std::vector<double>& t, const std::vector<double>& energy, double low, double high) {
    size_t peak = 0;
    for (size_t i = 0; i < energy.size(); ++i)
        if (energy[i] > energy[peak]) peak = i;
    std::vector<double> x, y;
    // The last crossing of `low` before the peak starts the window.
    size_t first = 0;
    for (size_t i = 0; i < peak; ++i)
        if (energy[i] < low * energy[peak]) first = i + 1;
    for (size_t i = first; i < peak && energy[i] < high * energy[peak]; ++i) {
        x.push_back(t[i]);
        y.push_back(0.5 * std::log(energy[i]));
    }
    if (x.size() < 3) return 0;
    return slope(x, y);
}

}  // namespace iris::sim::test
