#include "sim/output.h"

#include <cmath>
#include <cstdio>
#include <type_traits>

#include "core/error.h"
#include "io/openpmd.h"
#include "sim/units.h"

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

MeshBrick collect_mesh_brick(Simulation& sim, long long particle_stride) {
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
        b.periodic[size_t(a)] = sim.config().periodic[a];
    }
    b.smoothing_passes = sim.config().smoothing;
    b.particle_shape = sim.config().shape;
    b.pusher = sim.config().pusher == Pusher::boris ? "Boris" : sim.config().pusher == Pusher::vay ? "Vay" : "other";
    b.records.push_back(copy_record(sim, "E", sim.field("E"), kElectricField));
    b.records.push_back(copy_record(sim, "B", sim.field("B"), kMagneticField));
    b.records.push_back(copy_record(sim, "J", sim.field("J"), kCurrentDensity));
    b.records.back().time_offset = -0.5 * info.dt;  // J^{n+½} of the step that led here
    b.records.push_back(copy_record(sim, "rho", sim.node_charge_density(), kChargeDensity));
    for (auto& s : sim.species()) {
        std::string name = s->name() + "_charge_density";
        b.records.push_back(copy_record(sim, name, sim.field(name), kChargeDensity));
    }
    if (particle_stride > 0)
        for (auto& s : sim.species()) {
            ParticleRecord p;
            p.name = s->name();
            p.charge = s->charge() * kElementaryCharge;
            p.mass = s->mass() * kElectronMass;
            const size_t n = size_t(s->count());
            auto sampled = [&](const auto* column, auto& out, float scale) {
                std::remove_reference_t<decltype(out)> host(n);
                detail::copy(Backend::cpu, host.data(), info.backend, column, n * sizeof(host[0]));
                out.reserve(n / size_t(particle_stride) + 1);
                for (size_t i = 0; i < n; i += size_t(particle_stride)) out.push_back(host[i] * scale);
            };
            for (int c = 0; c < 3; ++c) {
                sampled(s->cells(c), p.cell[c], 1);
                sampled(s->component(c), p.offset[c], 1.0f);
                sampled(s->component(3 + c), p.momentum[c], 1.0f);
            }
            sampled(s->component(6), p.weighting, float(particle_stride));  // the sample stands for all it skips
            b.species.push_back(std::move(p));
        }
    return b;
}

std::string openpmd_file_pattern(const std::string& dir, const std::string& name) {
    std::string file = name.find("%T") == std::string::npos ? name + "_%T.h5" : name;
    return dir.empty() || dir == "." || (!file.empty() && file[0] == '/') ? file : dir + "/" + file;
}

std::string openpmd_path(const std::string& dir, const std::string& name, uint64_t step) {
    std::string path = openpmd_file_pattern(dir, name);
    path.replace(path.rfind("%T"), 2, std::to_string(step));
    return path;
}

bool openpmd_available() { return true; }

std::string write_mesh_brick(MPI_Comm comm, const std::string& pattern, const MeshBrick& brick) {
    OpenPMDIteration iteration;
    iteration.index = brick.step;
    iteration.time = brick.time;
    iteration.dt = brick.dt;
    iteration.field_solver = "Yee";
    if (brick.smoothing_passes > 0) {
        iteration.current_smoothing = "Binomial";
        iteration.current_smoothing_parameters =
            "period=1;numPasses=" + std::to_string(brick.smoothing_passes) + ";compensator=false";
    }
    OpenPMDGrid grid;
    grid.cells = brick.global_cells;
    grid.cell_size = brick.cell_size;
    for (int a = 0; a < 3; ++a) {
        grid.window_offset[a] = int(std::lround(brick.global_offset[size_t(a)] / brick.cell_size[size_t(a)]));
        grid.periodic[size_t(a)] = brick.periodic[size_t(a)];
    }
    std::vector<OpenPMDMesh> meshes;
    for (const MeshRecord& r : brick.records) {
        OpenPMDMesh m;
        m.name = r.name;
        m.components = int(r.data.size());
        m.unit_si = r.unit_si;
        m.unit_dimension = r.unit_dimension;
        m.lo = brick.local_lo;
        m.hi = {brick.local_lo.x + brick.local_cells.x, brick.local_lo.y + brick.local_cells.y,
                brick.local_lo.z + brick.local_cells.z};
        for (size_t c = 0; c < r.data.size() && c < 3; ++c) {
            m.position[c] = {r.position[c][0], r.position[c][1], r.position[c][2]};
            m.data[c] = r.data[c].data();
        }
        m.time_offset = r.time_offset;
        meshes.push_back(m);
    }
    std::vector<OpenPMDSpecies> species;
    for (const ParticleRecord& p : brick.species) {
        OpenPMDSpecies sp;
        sp.name = p.name;
        sp.charge = p.charge;
        sp.mass = p.mass;
        sp.particle_shape = brick.particle_shape;
        sp.particle_push = brick.pusher;
        sp.momentum_time_offset = -0.5 * brick.dt;  // u^{n+½}, which moved the particles to x^{n+1}
        sp.count = (long long)p.weighting.size();
        for (int c = 0; c < 3; ++c) {
            sp.cell[c] = p.cell[c].data();
            sp.offset[c] = p.offset[c].data();
            sp.momentum[c] = p.momentum[c].data();
        }
        sp.weighting = p.weighting.data();
        species.push_back(sp);
    }
    return write_openpmd(comm, pattern, iteration, grid, meshes, species);
}

}  // namespace iris::sim
