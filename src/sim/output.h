// openPMD 1.1 (ED-PIC) output of the mesh records. This side gathers, on every rank, what the
// standard asks for (record names, unitSI, unitDimension, gridSpacing, gridGlobalOffset,
// axisLabels, per-component position) and a host copy of the rank's owned cells; the HDF5 writer
// (src/io/openpmd) writes the bricks of all ranks collectively into one file per step.
#pragma once

#include <mpi.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/simulation.h"

namespace iris::sim {

struct MeshRecord {
    std::string name;                      // "E", "B", "J", "<species>_charge_density", ...
    std::vector<std::string> components;   // {"x", "y", "z"}, or empty for a scalar record
    std::vector<std::vector<float>> data;  // one array per component (one for scalars): owned cells, x fastest
    std::vector<std::array<float, 3>> position;  // per component, in cells, axis order x y z
    double unit_si = 1;
    std::array<double, 7> unit_dimension{};  // powers of L, M, T, I, θ, N, J
    double time_offset = 0;                  // s after the step's time (J is of the half step before)
};

// One species' particles of this rank on the host (every `stride`-th, its weighting times stride).
struct ParticleRecord {
    std::string name;
    double charge = 0, mass = 0;  // SI, of one real particle
    std::vector<int32_t> cell[3];  // window cells
    std::vector<float> offset[3], momentum[3], weighting;  // offset in the cell, [0, 1)
};

struct MeshBrick {
    uint64_t step = 0;
    double time = 0, dt = 0;               // s
    Int3 global_cells{1, 1, 1};
    Int3 local_lo{0, 0, 0}, local_cells{1, 1, 1};  // window cells of this rank's brick
    std::array<double, 3> cell_size{};     // gridSpacing, m
    std::array<double, 3> global_offset{}; // gridGlobalOffset, m (the moving window's position)
    std::array<std::string, 3> axis_labels{"x", "y", "z"};  // data are x fastest
    std::array<bool, 3> periodic{true, true, true};
    long long smoothing_passes = 0;        // binomial passes over J
    int particle_shape = 2;                // 1 CIC, 2 TSC
    std::string pusher = "Boris";          // ED-PIC particlePush
    std::vector<MeshRecord> records;
    std::vector<ParticleRecord> species;
};

// The records of the current step: E, B, J, rho (all species, on the nodes, where div E = ρ/ε0
// holds; filtered as J when --smoothing) and each species' charge density, and every
// `particle_stride`-th particle of each species (0: none). Collective.
MeshBrick collect_mesh_brick(Simulation& sim, long long particle_stride = 1);

// The files of a run: NAME inside `dir`, with "_%T.h5" appended unless NAME holds %T (the step).
std::string openpmd_file_pattern(const std::string& dir, const std::string& name);
// The file of one step: the pattern with %T replaced by the step.
std::string openpmd_path(const std::string& dir, const std::string& name, uint64_t step);

// Writes one step's bricks of all ranks (collective over `comm`) through the HDF5 writer of
// src/io/openpmd into `pattern` (holding %T) and returns the file's path. Throws iris::Error on
// every rank when the file cannot be written.
std::string write_mesh_brick(MPI_Comm comm, const std::string& pattern, const MeshBrick& brick);

// Whether write_mesh_brick can write files in this build (checked at start-up, so that
// --openPMD.period fails in the first second, not after hours).
bool openpmd_available();

}  // namespace iris::sim
