// openPMD 1.1 output with the ED-PIC extension (github.com/openPMD/openPMD-standard, tag 1.1.0):
// one HDF5 file per iteration ("fileBased"), readable by openPMD-viewer, openPMD-api and h5py.
//
// Axis order. Iris's arrays are x fastest; HDF5 datasets are C order (last index fastest), so a
// dataset's shape is (nz, ny, nx) and every per-axis attribute (axisLabels, gridSpacing,
// gridGlobalOffset, position, fieldBoundary) is listed slowest axis first: z, y, x. The structs
// below take everything in x, y, z order; only the file holds the reversed order.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <mpi.h>

#include "core/vec.h"

namespace iris {

// The global grid of one iteration: the simulated window, its cells and where it sits.
struct OpenPMDGrid {
    Int3 cells{1, 1, 1};                 // global cells x, y, z
    std::array<double, 3> cell_size{1, 1, 1};  // metres
    Int3 window_offset{0, 0, 0};         // cells the moving window has moved (gridGlobalOffset = offset * cell_size)
    std::array<bool, 3> periodic{true, true, true};  // else open (fields absorbed, particles leave)
};

// One iteration: its number and time, and the method attributes ED-PIC requires.
struct OpenPMDIteration {
    uint64_t index = 0;   // the step; "%T" in the file name and the /data/%T/ group
    double time = 0;      // seconds
    double dt = 0;        // seconds
    std::string field_solver = "Yee";        // ED-PIC fieldSolver: Yee, CK, Lehe, DS, PSTD, PSATD, other, none
    std::string current_smoothing = "none";  // ED-PIC currentSmoothing: Binomial, other, none
    std::string current_smoothing_parameters;  // required when smoothing, e.g. "period=1;numPasses=1;compensator=false"
};

// One mesh record (a field) and this rank's part of it.
struct OpenPMDMesh {
    std::string name;       // "E", "B", "J", "e_density", ...
    int components = 1;     // 1: a scalar record; 3: components x, y, z
    double unit_si = 1;     // stored value * unit_si = SI value
    // Powers of the SI base units (length, mass, time, current, temperature, amount, luminous
    // intensity): E is {1, 1, -3, -1, 0, 0, 0} (V/m), B {0, 1, -2, -1, 0, 0, 0} (T).
    std::array<double, 7> unit_dimension{};
    Vec3 position[3] = {{0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}};  // per component, x y z, in cells
    double time_offset = 0;  // seconds after `time` at which this record holds (B leads E by dt/2 in leap-frog)
    // This rank's brick: global cells [lo, hi), and per component a host array of exactly these
    // cells, x fastest, no guards (the writer reads it, never keeps it). An empty brick is allowed.
    Int3 lo{0, 0, 0}, hi{0, 0, 0};
    const float* data[3] = {nullptr, nullptr, nullptr};
};

// One particle species and this rank's particles: host arrays of `count` each (the writer reads
// them, never keeps them); the ranks' particles are written one after the other.
struct OpenPMDSpecies {
    std::string name;                     // "electrons", ...
    double charge = 0, mass = 0;          // C and kg of one real particle (constant records)
    double particle_shape = 2;            // ED-PIC particleShape: 1 CIC, 2 TSC
    std::string particle_push = "Boris";  // ED-PIC particlePush: Boris, Vay, other
    double momentum_time_offset = 0;      // s: leap-frog momenta lag the positions by dt/2
    long long count = 0;
    // Positions as a cell of the window and the offset inside it, in [0, 1), written as
    // positionOffset (the cell plus the grid's window offset, int32) and position (the offset),
    // both with unitSI = the cell size: exact wherever the particle is.
    const int32_t* cell[3] = {nullptr, nullptr, nullptr};
    const float* offset[3] = {nullptr, nullptr, nullptr};
    const float* momentum[3] = {nullptr, nullptr, nullptr};  // u = γβ: unitSI = m c (kg m/s)
    const float* weighting = nullptr;                        // real particles per macro-particle
};

// Collective over `comm`: writes one iteration to `file_pattern` with "%T" replaced by the
// iteration's index (e.g. "out/simData_%T.h5") and returns that path on every rank. The record
// list's names and components must agree on every rank; its units and positions are taken from
// rank 0; each rank gives its own brick, and the bricks of a record must tile the grid exactly.
//
// Serial HDF5: rank 0 receives the bricks one component of one rank at a time and writes each to
// its hyperslab, so rank 0 holds one extra brick component (the largest other rank's) and every
// rank waits until the whole file is written. Parallel HDF5 (every rank writing its hyperslab
// collectively) is the next step for large runs. The file is written under a temporary name and
// renamed when complete, so a reader never sees half an iteration.
//
// Throws iris::Error on every rank, with the same line, when the records disagree, the bricks
// do not tile the grid, or the file cannot be written.
// Particles (`species`, the same names in the same order on every rank) go to
// /data/%T/particles/<name>/ with the records ED-PIC requires (position, positionOffset, momentum,
// weighting, charge and mass, each with unitSI, unitDimension, timeOffset, macroWeighted,
// weightingPower) and the species' method attributes.
std::string write_openpmd(MPI_Comm comm, const std::string& file_pattern, const OpenPMDIteration& iteration,
                          const OpenPMDGrid& grid, const std::vector<OpenPMDMesh>& meshes,
                          const std::vector<OpenPMDSpecies>& species = {});

// One mesh record as read back: every attribute the standard and ED-PIC require, stored-order
// arrays as they are in the file (slowest axis first), and the values x fastest.
struct OpenPMDComponent {
    std::string name;                 // "x", "y", "z", or "" for a scalar record
    double unit_si = 0;
    std::vector<double> position;     // as stored: z, y, x
    std::vector<float> values;        // cells.x * cells.y * cells.z, x fastest
};

struct OpenPMDMeshData {
    // The file (root attributes).
    std::string openpmd, base_path, meshes_path, particles_path, iteration_encoding, iteration_format;
    uint32_t openpmd_extension = 0;
    std::string software, software_version, date;
    // The iteration.
    uint64_t iteration = 0;
    double time = 0, dt = 0, time_unit_si = 0;
    // The meshes group (ED-PIC).
    std::string field_solver, current_smoothing, charge_correction;
    std::vector<std::string> field_boundary, particle_boundary;  // two per axis, as stored
    // The record.
    std::string name, geometry, data_order, field_smoothing;
    std::vector<std::string> axis_labels;  // as stored
    std::vector<double> grid_spacing, grid_global_offset;  // as stored
    double grid_unit_si = 0, time_offset = 0;
    std::array<double, 7> unit_dimension{};
    Int3 cells{0, 0, 0};  // x, y, z
    std::vector<OpenPMDComponent> components;
};

// Reads the record `name` of the file's one iteration (a file-based series, or a group-based one
// holding one iteration). Throws iris::Error naming the file and what is missing or malformed; C-order
// cartesian 3D meshes with axisLabels (z, y, x) or (x, y, z), float32 or float64 values, and
// constant record components (a "value" and a "shape", no data) are read; values come back x fastest.
OpenPMDMeshData read_openpmd_mesh(const std::string& path, const std::string& name);

// A per-axis attribute as stored (gridSpacing, gridGlobalOffset: in axisLabels order) in x, y, z order.
std::array<double, 3> xyz_order(const OpenPMDMeshData& mesh, const std::vector<double>& stored);

}  // namespace iris
