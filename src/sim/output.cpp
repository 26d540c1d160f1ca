#include "sim/output.h"

#include <cstdio>

#include "core/error.h"

namespace iris::sim {

namespace {

// SI base dimensions of each record (L, M, T, I, θ, N, J).
constexpr std::array<double, 7> kElectricField{1, 1, -3, -1, 0, 0, 0};  // V/m
constexpr std::array<double, 7> kMagneticField{0, 1, -2, -1, 0, 0, 0};  // T
constexpr std::array<double, 7> kCurrentDensity{-2, 0, 0, 1, 0, 0, 0};  // A/m²
constexpr std::array<double, 7> kChargeDensity{-3, 0, 1, 1, 0, 0, 0};   // C/m³

MeshRecord copy_record(const Simulation& sim, const std::string& name, const FieldRef& f, std::array<double, 7> dim) {
    MeshRecord r;
    r.name = name;
    r.unit_si = f.unit_si;
    r.unit_dimension = dim;
    const Int3 lo = sim.info().local_lo, hi = sim.info().local_hi;
    const Int3 n{hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
    const size_t stored = size_t(f.extent.x) * f.extent.y * f.extent.z;
    std::vector<float> host(stored * size_t(f.components));
    detail::copy(Backend::cpu, host.data(), sim.info().backend, f.data, host.size() * sizeof(float));
    for (int c = 0; c < f.components; ++c) {
        if (f.components == 3) r.components.push_back(std::string(1, "xyz"[c]));
        r.position.push_back({f.stagger[c].x, f.stagger[c].y, f.stagger[c].z});
        std::vector<float> owned(size_t(n.x) * n.y * n.z);
        for (int k = 0; k < n.z; ++k)
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i) {
                    long long s = (lo.x + i - f.data_lo.x) * f.stride_x + (lo.y + j - f.data_lo.y) * f.stride_y +
                                  (lo.z + k - f.data_lo.z) * f.stride_z + c * f.component_stride;
                    owned[size_t(i + size_t(n.x) * (j + size_t(n.y) * k))] = host[size_t(s)];
                }
        r.data.push_back(std::move(owned));
    }
    return r;
}

}  // namespace

MeshBrick collect_mesh_brick(Simulation& sim) {
    MeshBrick b;
    SimulationInfo info = sim.info();
    b.step = sim.step_index();
    b.time = sim.time();
    b.dt = info.dt;
    b.global_cells = info.global_cells;
    b.local_lo = info.local_lo;
    b.local_cells = {info.local_hi.x - info.local_lo.x, info.local_hi.y - info.local_lo.y, info.local_hi.z - info.local_lo.z};
    for (int a = 0; a < 3; ++a) {
        b.cell_size[size_t(a)] = sim.config().cell[a];
        b.global_offset[size_t(a)] = info.window_offset[a] * sim.config().cell[a];
    }
    b.records.push_back(copy_record(sim, "E", sim.field("E"), kElectricField));
    b.records.push_back(copy_record(sim, "B", sim.field("B"), kMagneticField));
    b.records.push_back(copy_record(sim, "J", sim.field("J"), kCurrentDensity));
    for (auto& s : sim.species()) {
        std::string name = s->name() + "_charge_density";
        b.records.push_back(copy_record(sim, name, sim.field(name), kChargeDensity));
    }
    return b;
}

std::string openpmd_path(const std::string& dir, const std::string& name, uint64_t step) {
    std::string file = name;
    auto at = file.find("%T");
    if (at != std::string::npos) {
        file.replace(at, 2, std::to_string(step));
    } else {
        char suffix[32];
        std::snprintf(suffix, sizeof suffix, "_%06llu.h5", (unsigned long long)step);
        file += suffix;
    }
    return dir.empty() || dir == "." || (!file.empty() && file[0] == '/') ? file : dir + "/" + file;
}

bool openpmd_available() { return false; }

void write_mesh_brick(MPI_Comm comm, const std::string& path, const MeshBrick& brick) {
    // The collective HDF5 writer of src/io/openpmd takes exactly this brick; until this build
    // links it, output is refused with the reason.
    throw Error("--openPMD.period: " + path + " cannot be written, this build has no openPMD writer (src/io/openpmd)");
}

}  // namespace iris::sim
