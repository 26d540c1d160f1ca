// One particle species as a structure of arrays (position as an integer cell of the window plus a
// float offset in [0, 1) inside it, momentum u = γβ, weighting = real particles per
// macro-particle), and the particle kernels: loading, the fused gather–push–deposit step, migration
// between bricks, densities. A position stored as one float32 global coordinate would move in
// steps of 2^-11 cells beyond cell 4096; the offset keeps 2^-24 anywhere (PIConGPU's scheme).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "exec/device.h"
#include "sim/domain.h"
#include "sim/fields.h"
#include "sim/layout.h"
#include "sim/config.h"
#include "sim/pusher.h"

namespace iris::sim {

struct ParticleArrays {
    int* cell[3] = {nullptr, nullptr, nullptr};       // window cell per axis
    float* offset[3] = {nullptr, nullptr, nullptr};   // position inside the cell, [0, 1)
    float* u[3] = {nullptr, nullptr, nullptr};
    float* w = nullptr;
};

// How a species' momenta start (beyond the thermal spread).
enum class Drift { none, counter_streaming_y, shear_y, wave_x };

// How particles are placed: `ppc` per cell with random offsets, weight density·V/ppc scaled by
// the density profile along y (physical position, moving window included).
struct PlasmaLoad {
    int ppc = 0;
    uint64_t seed = 1;             // positions (species loaded with the same seed share them)
    uint64_t momentum_seed = 2;
    float weight = 0;              // real particles per macro-particle at full density
    float thermal_u = 0;           // σ of each momentum component (sqrt(kT/mc²) of this species)
    Drift drift = Drift::none;
    float drift_u = 0;             // γβ of the streams, or the wave's amplitude
    int mode = 1;                  // wave_x: wavelengths per box
    Int3 global_cells{1, 1, 1};
    // Density profile along y, in cells of the physical grid: zero before `start`, rising
    // linearly over `ramp`, then 1. start = ramp = 0 is uniform.
    float profile_start = 0, profile_ramp = 0;
    // A lattice start puts the ppc particles of a cell on lattice.x · lattice.y · lattice.z points
    // ((q + ½)/n along each axis); Placement::random draws their offsets.
    Placement placement = Placement::random;
    Int3 lattice{1, 1, 1};
};

// ppc as nx·ny·nz, as near a cube as it factors (ties: the most points along y).
Int3 lattice_for(int ppc);

class Species {
public:
    // Float columns: offset x y z, u x y z, w (component(f)); the cells are cells(axis).
    static constexpr int kFloats = 7;

    Species(Backend backend, std::string name, double charge, double mass, bool pushed);

    const std::string& name() const { return name_; }
    double charge() const { return charge_; }  // in e
    double mass() const { return mass_; }      // in m_e
    bool pushed() const { return pushed_; }
    int64_t count() const { return count_; }
    Backend backend() const { return backend_; }
    ParticleArrays arrays();
    const float* component(int f) const { return data_[f].data(); }
    const int* cells(int axis) const { return cell_[axis].data(); }

    // Adds the particles of `cells` (storage box of the layout) at window offset `offset_y`
    // (physical y cell = window y + offset_y), dropping those where the profile is zero.
    void load(const Layout& l, Box3 cells, int offset_y, const PlasmaLoad& p);
    // Appends particles from host memory.
    void append(const std::vector<PackedParticle>& packed);
    // Sends particles that left the brick to the neighbours (axis by axis, so diagonal moves
    // take two or three hops), wraps periodic axes, drops particles past open boundaries.
    void migrate(Domain& domain);
    // Removes every particle whose weighting is zero.
    void remove_empty();
    // Moves every particle by `cells` along y (the moving window): exact, the cells change.
    void shift_y(int cells);

private:
    void reserve(int64_t n);
    // Removes the `m` particles listed in list_ (flags_ nonzero) by moving kept ones from the end.
    void compact(int64_t m);

    Backend backend_;
    std::string name_;
    double charge_, mass_;
    bool pushed_;
    int64_t count_ = 0, capacity_ = 0;
    Buffer<int> cell_[3];
    Buffer<float> data_[kFloats];
    Buffer<int> flags_, list_, fill_;
    Buffer<int> counters_;
    Buffer<PackedParticle> send_;
};

struct PushParams {
    float dt = 0;
    float qm_dt2 = 0;             // (q/m)·dt/2
    float inv_d[3] = {1, 1, 1};   // 1 / cell size (internal length) per axis
    float charge_density = 0;     // normalised charge density of one real particle spread over a cell
    Pusher pusher = Pusher::boris;
    int shape = 2;
};

// Gathers E and B at each particle, pushes it, moves it, and deposits its Esirkepov current into
// f.j (guards included; add_guards afterwards).
void push_and_deposit(Species& s, Fields& f, const PushParams& p);

// Deposits Σ value·shape of the species into a scalar array over the layout (guards included):
// what = 0 charge density, 1 kinetic energy density (internal units). `shift` = 0 puts values on
// nodes, 0.5 on cell centres.
void deposit_density(Species& s, const Layout& l, float* out, int what, float shift, int shape, float charge_density,
                     float energy_density);

// Σ weight·(γ-1)·mass over the species (internal energy units: m_e c² per real particle).
double kinetic_energy(Species& s, Buffer<double>& scratch);

}  // namespace iris::sim
