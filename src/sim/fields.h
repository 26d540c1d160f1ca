// The electromagnetic fields of one brick on the Yee grid, and the field solver.
//
// Staggering inside cell (i,j,k), in cells: E_x at (i+½, j, k), E_y at (i, j+½, k), E_z at
// (i, j, k+½); B_x at (i, j+½, k+½), B_y at (i+½, j, k+½), B_z at (i+½, j+½, k); J like E; charge
// density at the node (i, j, k). With this placement the discrete div E sits on nodes, and the
// Esirkepov current makes dρ/dt + div J = 0 hold exactly there.
#pragma once

#include "exec/device.h"
#include "sim/layout.h"

namespace iris::sim {

struct Fields {
    Layout layout;
    Buffer<float> e, b, j;  // 3 components each, component c at offset c·layout.volume()
    // On the CPU `j` holds one private copy per OpenMP thread after the first (see DepositTarget);
    // sum_current_copies folds them into the first.
    int current_copies = 1;

    Fields(Backend backend, const Layout& l);
    Backend backend() const { return e.backend(); }
    VectorField view(Buffer<float>& f) {
        int64_t v = layout.volume();
        return {{f.data(), f.data() + v, f.data() + 2 * v}};
    }
};

// Cell size and step in internal units (dx = 1).
struct SolverStep {
    float dt;
    float inv_d[3];  // 1 / cell size per axis
};

void sum_current_copies(Fields& f);

// B -= dt·curl E over every cell whose stencil is stored (guards refreshed afterwards).
void advance_b(Fields& f, SolverStep s, float dt);
// E += dt·(curl B - J).
void advance_e(Fields& f, SolverStep s);

// Exponential damping of E and B in the layers next to every open global boundary, like
// PIConGPU's ExponentialDamping absorber: multiplied per step by exp(-strength[a]·d²) at depth d
// (1 at the innermost damped cell ... cells[a] at the outer edge) along each axis a. Simulation sets
// strength[a] = S·(32/cells[a])³·(c dt/Δa) from --absorber.strength S, so that light crossing the
// layer at normal incidence is damped by the same total, exp(-S·Σd²·(32/n)³) ≈ exp(-11) for the
// default S = 1e-3, whatever the layer's thickness and the cell's size along the axis.
struct Absorber {
    Int3 cells{0, 0, 0};
    float strength[3] = {0, 0, 0};
    bool open_low[3] = {false, false, false}, open_high[3] = {false, false, false};
    Int3 global_cells{0, 0, 0};
};
void apply_absorber(Fields& f, const Absorber& a);

// One binomial (1-2-1 per axis) pass over `components` arrays of the layout (each `volume` floats,
// one after the other); the guards must be filled first. `scratch` holds components·volume floats.
void smooth_binomial(Backend backend, const Layout& l, float* data, int components, float* scratch);
// The same pass over J (3 components).
void smooth_current(Fields& f, Buffer<float>& scratch);

// Σ over owned cells of (E² + B²)/2 (internal units): {E part, B part}.
void field_energy(Fields& f, double out[2]);

}  // namespace iris::sim
