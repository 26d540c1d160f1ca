// The perfectly matched layer on the open boundaries: a convolutional PML (CPML, Roden and Gedney,
// Microw. Opt. Technol. Lett. 27, 334, 2000) on the Yee grid, as WarpX and PIConGPU use.
//
// In a layer of n cells along axis a every derivative ∂/∂a in the curl of E and of B gains a
// running convolution ψ ← b ψ + c ∂F/∂a, b = exp(−σΔt), c = b − 1 (κ = 1, α = 0: no stretching,
// no frequency shift). σ grows from 0 at the layer's inner face to σ_max at the outer one as the
// depth cubed. Half the usual optimum, σ_max = 0.4 (m + 1)/Δa (c = ε0 = 1; Taflove and Hagness
// ch. 7 give 0.8 (m + 1)/Δa) reflects least on this grid, whose B advances in two half steps:
// at normal incidence on λ = 12 cells it sends back 7.5e-4 of the amplitude from 16 layers and
// 2.1e-5 from 32 (the theoretical round trip through the layer, exp(−2σ_max nΔ/(m + 1)), is
// 2.8e-6 at 16 and below 1e-11 at 32), where exponential damping of 16 layers sends back 1.3e-2
// (Absorber.* in tests/sim/validation_test.cpp).
// The Yee update runs unchanged everywhere and the layers add their ψ terms afterwards
// (correct_e, correct_b), one kernel per axis over the owned cells inside that axis's layers;
// ψ is kept only there, two components for E and two for B per axis.
#pragma once

#include "exec/device.h"
#include "sim/fields.h"
#include "sim/layout.h"

namespace iris::sim {

// One axis's layers as this rank owns them: owned-cell ranges along the axis (local indices, 0 at
// the first owned cell) of the low and the high layer; an empty range where the rank has none.
struct PmlSlab {
    int axis = 0;
    int low_begin = 0, low_end = 0, high_begin = 0, high_end = 0;
    int64_t count = 0;           // owned cells in both ranges
    Buffer<float> psi_e, psi_b;  // 2 components each (the field components other than `axis`), `count` apiece
};

// The grading of one axis: layer thickness, the global cells along the axis and which ends are open.
struct PmlGrading {
    int layers = 0, cells = 0;
    bool low = false, high = false;
    float sigma_max = 0;
    // σ at global position x (in cells: nodes at integers) along the axis.
    IRIS_CPU_GPU IRIS_INLINE float sigma_at(float x) const {
        float depth = 0;
        if (low && x < float(layers)) depth = (float(layers) - x) / float(layers);
        else if (high && x > float(cells - layers)) depth = (x - float(cells - layers)) / float(layers);
        return sigma_max * depth * depth * depth;
    }
};

class Pml {
public:
    // `layers` per axis (0: none), the open ends of this rank (at a global boundary), the grid's
    // cells and the solver's inverse cell sizes and step (internal units).
    Pml(Backend backend, const Layout& l, Int3 global_cells, Int3 layers, const bool open_low[3], const bool open_high[3],
        const float inv_d[3], float dt);
    bool active() const;
    // After advance_e (B of the half step between) and after each advance_b (E of that time,
    // `dt` its half step).
    void correct_e(Fields& f, float dt);
    void correct_b(Fields& f, float dt);
    // The moving window moved the fields one cell down along y: the memory moves with them (rows
    // past a rank's end of a layer start again from zero).
    void shift_y();

private:
    Backend backend_;
    Layout layout_;
    PmlSlab slabs_[3];
    PmlGrading grading_[3];
    float inv_d_[3] = {1, 1, 1};
};

}  // namespace iris::sim
