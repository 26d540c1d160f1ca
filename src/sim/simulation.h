// One rank's share of the PIC simulation: the brick's fields, the species, the step loop
// (push + deposit, current exchange, field solve, migration, moving window) and what is measured
// from it (energies, the Gauss-law residual, derived grid quantities for plugins).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <mpi.h>

#include "sim/config.h"
#include "sim/domain.h"
#include "sim/fields.h"
#include "sim/laser.h"
#include "sim/plugin.h"
#include "sim/pml.h"
#include "sim/species.h"
#include "sim/units.h"

namespace iris::sim {

struct Energies {
    double e = 0, b = 0;                 // J, field energy in E and B
    std::vector<double> kinetic;         // J, per species
    double total_kinetic() const {
        double s = 0;
        for (double k : kinetic) s += k;
        return s;
    }
    double total() const { return e + b + total_kinetic(); }
};

// Where a step's time goes, when timing is on (CUDA events on the GPU): the particle phase
// (gather, push, deposit, current guard exchange, migration) and the field solver (B, E updates,
// absorber, guard exchanges).
struct StepTimings {
    double particles_ms = 0, fields_ms = 0;
    long long steps = 0;
};

class Simulation {
public:
    static constexpr int kGuard = 3;

    // Collective over `comm`; `config` must have passed finish_config.
    Simulation(const SimConfig& config, MPI_Comm comm);

    // One PIC step: t -> t + dt.
    void step();
    uint64_t step_index() const { return step_; }
    double time() const { return step_ * config_.dt; }  // seconds

    void set_timing(bool on) { timing_ = on; }
    StepTimings& timings() { return timings_; }

    // Collective measurements.
    Energies energies();
    // max over nodes of |div E - ρ/ε0| relative to e·n/ε0 of the configured density; with
    // --smoothing, ρ passed through the same binomial filter as J.
    double gauss_residual();

    SimulationInfo info() const;
    const SimConfig& config() const { return config_; }
    const Units& units() const { return units_; }
    Domain& domain() { return *domain_; }
    Fields& fields() { return *fields_; }
    std::vector<std::unique_ptr<Species>>& species() { return species_; }
    Species* find_species(const std::string& name);
    Int3 window_offset() const { return {0, window_offset_y_, 0}; }

    // The names plugins may ask for and the quantity of the current step (collective for derived
    // quantities; see DataConnector::field).
    std::vector<std::string> field_names() const;
    FieldRef field(const std::string& name);
    ParticleRef particles(const std::string& name);

    // Node charge density of all species with guards summed (internal units) into scratch.
    const Buffer<float>& charge_density();
    // The same as a scalar record on the nodes, filtered as J is with --smoothing (so that div E
    // = ρ/ε0 holds for it: gauss_residual), guards filled; valid until the next call. Collective.
    FieldRef node_charge_density();

private:
    void load_plasma(Box3 cells);
    void shift_window();
    FieldRef vector_ref(Buffer<float>& f, int kind);
    FieldRef scalar_ref(Buffer<float>& memory, double unit_si, const char* unit);
    void fill_j_guards();

    SimConfig config_;
    Units units_;
    std::unique_ptr<Domain> domain_;
    std::unique_ptr<Fields> fields_;
    std::vector<std::unique_ptr<Species>> species_;
    std::vector<PlasmaLoad> loads_;
    LaserSource laser_;
    Absorber absorber_;                 // --absorber damping
    std::unique_ptr<Pml> pml_;          // --absorber pml (where this rank touches a layer)
    SolverStep solver_;
    PushParams push_;
    float charge_density_ = 0;  // normalised density of one real particle per cell
    uint64_t step_ = 0;
    int window_offset_y_ = 0;
    double window_start_ = 0;  // internal time at which the moving window starts
    bool j_guards_valid_ = false;
    bool timing_ = false;
    StepTimings timings_;
    Buffer<float> scratch_, smooth_scratch_, rho_;
    Buffer<double> reduce_scratch_;
    // A derived quantity's memory, one per name asked for: a plugin binds several without copying
    // them out (the window shift and other derivations never touch it).
    std::map<std::string, Buffer<float>> derived_;
};

}  // namespace iris::sim
