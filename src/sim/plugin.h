// The plugin host's contract, in the shape of the thesis (and PIConGPU): a plugin registers its
// prefixed command-line options, is loaded with a data connector once the options are parsed, is
// notified every `period`-th step from `start`, may hold the simulation (pause) while it keeps
// working, and is unloaded at the end. The sim knows nothing of rendering: what a plugin sees is
// plain views of the simulation's own arrays (device memory on the CUDA backend) and its geometry.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <mpi.h>

#include "core/vec.h"
#include "exec/device.h"

namespace iris::sim {

// One grid quantity of the local brick, where it already lives. Element (i,j,k) (global cell
// indices), component c, is data[(i-data_lo.x)*stride_x + (j-data_lo.y)*stride_y +
// (k-data_lo.z)*stride_z + c*component_stride]. `data_lo` is the brick's first owned cell minus
// the guard. `stagger` is where component c sits inside cell (i,j,k) in units of a cell (0.5 =
// cell centre): Yee E_x is at (0.5, 0, 0), B_x at (0, 0.5, 0.5); derived quantities are cell-centred.
struct FieldRef {
    const float* data = nullptr;
    Int3 data_lo{0, 0, 0};
    Int3 extent{0, 0, 0};       // stored cells, guards included
    long long stride_x = 1, stride_y = 0, stride_z = 0;
    int components = 1;          // 1 or 3
    long long component_stride = 0;
    int guard = 0;               // guard cells stored on each side of the owned brick
    Vec3 stagger[3] = {{0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}};
    double unit_si = 1.0;        // multiply a stored value by this to get SI (V/m, T, A/m², C/m³, J/m³, W/m²)
    std::string unit;            // that SI unit's symbol ("V/m", "T", "A/m^2", "C/m^3", "J/m^3", "W/m^2")
};

// One species' particles, structure of arrays, in place. A position is a cell of the window and
// the offset in [0, 1) inside it (cell 3, offset 0.25: a quarter into cell 3); momenta are u = γβ
// (dimensionless).
struct ParticleRef {
    std::string species;
    int64_t count = 0;
    const int* cell[3] = {nullptr, nullptr, nullptr};
    const float* offset[3] = {nullptr, nullptr, nullptr};
    const float* momentum[3] = {nullptr, nullptr, nullptr};
    const float* weighting = nullptr;  // real particles per macro-particle
    double charge_si = 0, mass_si = 0;
};

// What every rank knows of the run's geometry. The simulated box is the window: global cells
// [window_offset, window_offset + global_cells) of the (unbounded along y with -m) physical grid;
// cell (i,j,k) of the window is centred at ((i + window_offset.x + ½)dx, ...) metres.
struct SimulationInfo {
    Int3 global_cells{1, 1, 1};
    Vec3 cell_size{1, 1, 1};     // metres
    Int3 decomposition{1, 1, 1};
    Int3 rank_coords{0, 0, 0};
    Int3 local_lo{0, 0, 0}, local_hi{1, 1, 1};  // owned cells of this rank, window indices
    Int3 window_offset{0, 0, 0};                 // cells the moving window has moved (y only)
    double dt = 0;               // seconds
    Backend backend = Backend::cpu;
    MPI_Comm comm = MPI_COMM_WORLD;
    std::string scenario;
    std::string output_dir = ".";  // where plugins write files (PNG frames)
};

class DataConnector {
public:
    virtual ~DataConnector() = default;
    virtual SimulationInfo info() const = 0;
    virtual uint64_t step() const = 0;
    virtual double time() const = 0;  // seconds
    // Names of the grid quantities: "E", "B", "J" (3-vectors, staggered, in place) and derived
    // scalars computed on demand, each into memory of its own: "E_magnitude", "B_magnitude",
    // "J_magnitude", "field_energy_density", "poynting_magnitude", "charge_density" (all species),
    // "<species>_charge_density", "<species>_energy_density".
    virtual std::vector<std::string> field_names() const = 0;
    // The named quantity of the current step, valid until the next step (a derived one also until
    // the next call for the same name; asking for another leaves it be). Collective for derived
    // quantities that need a guard exchange. Throws iris::Error naming an unknown field.
    virtual FieldRef field(const std::string& name) = 0;
    virtual std::vector<std::string> species_names() const = 0;
    virtual ParticleRef particles(const std::string& species) = 0;
};

// Prefixed command-line options a plugin registers ("--insitu.period N"). The host parses the
// command line once; an unknown option or a bad value is one clear error line.
class OptionRegistry {
public:
    enum class Kind { integer, number, text, flag };
    struct Option {
        std::string name;  // without the leading "--"
        std::string help;
        Kind kind;
        void* target;
        std::string default_text;
    };
    void add_integer(const std::string& name, const std::string& help, long long* target) { add(name, help, Kind::integer, target, std::to_string(*target)); }
    void add_number(const std::string& name, const std::string& help, double* target) { add(name, help, Kind::number, target, std::to_string(*target)); }
    void add_text(const std::string& name, const std::string& help, std::string* target) { add(name, help, Kind::text, target, *target); }
    void add_flag(const std::string& name, const std::string& help, bool* target) { add(name, help, Kind::flag, target, *target ? "on" : "off"); }
    const std::vector<Option>& options() const { return options_; }

private:
    void add(const std::string& name, const std::string& help, Kind kind, void* target, std::string default_text) {
        options_.push_back({name, help, kind, target, std::move(default_text)});
    }
    std::vector<Option> options_;
};

class Plugin {
public:
    virtual ~Plugin() = default;
    virtual std::string name() const = 0;
    virtual void register_options(OptionRegistry& options) = 0;
    // After the options are parsed. A plugin that is not enabled by its options returns false
    // and is never called again. Collective over the simulation's communicator.
    virtual bool load(DataConnector& data) = 0;
    // Notification period and first step (read after load).
    virtual uint64_t period() const = 0;
    virtual uint64_t start() const { return 0; }
    // Called on every rank after step `step` when step >= start and (step - start) % period == 0.
    // Collective.
    virtual void notify(uint64_t step) = 0;
    // Called on every rank after every step (and once before the first): while it returns true
    // the host does not advance the simulation and calls it again. The plugin answers messages
    // meanwhile and must return the same value on every rank. Collective.
    virtual bool hold(uint64_t step) { return false; }
    // At the end of the run (or on a fatal error of the simulation). Collective.
    virtual void unload() = 0;
};

}  // namespace iris::sim
