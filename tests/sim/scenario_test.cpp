// Every scenario as `iris-sim --scenario NAME` starts it, at its default grid: the fields stay finite
// and its headline quantity does what the scenario is for (the laser enters and drives a wake, the
// Weibel filaments' B grows, the KHI shear layer rolls up, the thermal plasma keeps its energy, the
// Langmuir wave oscillates). On the CPU (CI) the runs are a few hundred steps, KHI with 2 instead of
// 25 particles per cell, lwfa with 1 (as the demo); the gpu label (IRIS_SIM_TEST_LARGE) runs the defaults whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/simulation.h"
#include "sim/units.h"
#include "sim_test_support.h"

namespace iris::sim {
namespace {

using test::large;

SimConfig defaults(const std::string& scenario) {
    SimConfig c;
    apply_scenario_defaults(scenario, c);
    c.backend = test::backend();
    c.quiet = true;
    finish_config(c, 1);
    return c;
}

// Whether every stored value of E and B is finite.
bool fields_finite(Simulation& sim) {
    for (const Buffer<float>* f : {&sim.fields().e, &sim.fields().b}) {
        std::vector<float> v(f->size());
        f->download(v.data(), v.size());
        for (float x : v)
            if (!std::isfinite(x)) return false;
    }
    return true;
}

TEST(Scenarios, LwfaEntersThePlasmaAndDrivesAWake) {
    // The defaults as the demo runs them (a0 = 2, 1 ppc on the CPU): 250 steps take the pulse's
    // peak 8 µm into the box, 6 µm into the plasma, where the bubble's charge separation exceeds the
    // plasma's own charge density.
    SimConfig c = defaults("lwfa");
    if (!large()) c.ppc = 1;
    Simulation sim(c, MPI_COMM_SELF);
    const Layout& l = sim.fields().layout;
    for (int n = 0; n < 250; ++n) sim.step();
    ASSERT_TRUE(fields_finite(sim));
    // The pulse: the centroid of E_x² along y.
    std::vector<float> ex = test::owned_component(sim, sim.fields().e, 0);
    double s = 0, sy = 0;
    for (int64_t n = 0; n < l.owned_volume(); ++n) {
        const double w = double(ex[size_t(n)]) * ex[size_t(n)];
        s += w;
        sy += w * ((n / l.cells.x) % l.cells.y + 0.5);
    }
    const double pulse = sy / s * c.cell[1];
    // The wake: the largest |ρ| (all species) behind the pulse, over e·n0.
    FieldRef rho = sim.field("charge_density");
    std::vector<float> all(size_t(l.volume()));
    detail::copy(Backend::cpu, all.data(), c.backend, rho.data, all.size() * sizeof(float));
    const double n0 = c.density / sim.units().density;
    double wake = 0;
    for (int64_t n = 0; n < l.owned_volume(); ++n)
        if (((n / l.cells.x) % l.cells.y + 0.5) * c.cell[1] < pulse) wake = std::max(wake, std::fabs(double(all[size_t(l.owned_index(n))])) / n0);
    std::printf("lwfa defaults after 250 steps: the pulse at %.2f um (the source at %.2f um, the plasma from %.1f um); "
                "largest |rho| behind it %.2f e n0\n",
                pulse * 1e6, laser_plane_y(c) * 1e6, c.plasma_start * 1e6, wake);
    EXPECT_GT(pulse, c.plasma_start + c.plasma_ramp + 4e-6);
    EXPECT_GT(wake, 0.5);
}

TEST(Scenarios, WeibelFilamentsGrowTheirMagneticField) {
    // The cold beams' B starts at zero and grows from the particles' noise: from its level after 10
    // steps, at about 0.4 ωp (Weibel.* fits it) over 250 steps (14/ωp): by far more than 1e3.
    SimConfig c = defaults("weibel");
    Simulation sim(c, MPI_COMM_SELF);
    const int steps = large() ? int(c.steps) : 250;
    for (int n = 0; n < 10; ++n) sim.step();
    const double seed = sim.energies().b;
    double peak = seed;
    for (int n = 10; n < steps; ++n) {
        sim.step();
        if (n % 20 == 19) peak = std::max(peak, sim.energies().b);
    }
    ASSERT_TRUE(fields_finite(sim));
    std::printf("weibel defaults, %d steps: B energy %.3g J after 10 steps -> largest %.3g J\n", steps, seed, peak);
    ASSERT_GT(seed, 0.0);
    EXPECT_GT(peak, 100 * seed);  // measured 600x
}

// Energy of B_z in the modes along y with k_y != 0 (the y mean of each x, z column removed), in the
// cells within 4 of the two shear layers at x = Nx/4 and 3Nx/4: the roll-up, not the layer's own
// k_y = 0 field.
double rollup_energy(Simulation& sim) {
    const Layout& l = sim.fields().layout;
    std::vector<float> bz = test::owned_component(sim, sim.fields().b, 2);
    const int nx = l.cells.x, ny = l.cells.y, nz = l.cells.z;
    double energy = 0;
    for (int k = 0; k < nz; ++k)
        for (int i = 0; i < nx; ++i) {
            const double d = std::min(std::fabs(i + 0.5 - 0.25 * nx), std::fabs(i + 0.5 - 0.75 * nx));
            if (d > 4) continue;
            double mean = 0;
            for (int j = 0; j < ny; ++j) mean += bz[size_t(i + int64_t(nx) * (j + int64_t(ny) * k))];
            mean /= ny;
            for (int j = 0; j < ny; ++j) {
                const double v = bz[size_t(i + int64_t(nx) * (j + int64_t(ny) * k))] - mean;
                energy += v * v;
            }
        }
    return energy;
}

TEST(Scenarios, KelvinHelmholtzShearLayersRollUp) {
    SimConfig c = defaults("khi");
    if (!large()) c.ppc = 2;  // CI: 2 instead of 25 per cell (a noisier seed, the same growth)
    Simulation sim(c, MPI_COMM_SELF);
    const int steps = large() ? int(c.steps) : 400;
    for (int n = 0; n < 20; ++n) sim.step();
    const double early = rollup_energy(sim);
    double peak = early;
    for (int n = 20; n < steps; ++n) {
        sim.step();
        if (n % 50 == 49) peak = std::max(peak, rollup_energy(sim));
    }
    ASSERT_TRUE(fields_finite(sim));
    std::printf("khi defaults (%lld ppc), %d steps: k_y != 0 energy of B_z at the shear layers %.3g -> largest %.3g\n",
                c.ppc, steps, early, peak);
    EXPECT_GT(peak, 100 * early);
}

TEST(Scenarios, ThermalPlasmaKeepsItsEnergy) {
    SimConfig c = defaults("thermal");
    Simulation sim(c, MPI_COMM_SELF);
    const int steps = large() ? int(c.steps) : 20;
    const double start = sim.energies().total();
    for (int n = 0; n < steps; ++n) sim.step();
    ASSERT_TRUE(fields_finite(sim));
    const double change = std::fabs(sim.energies().total() / start - 1);
    std::printf("thermal defaults, %d steps: relative change of the total energy %.3g\n", steps, change);
    EXPECT_LT(change, 1e-3);  // the 1000-step validation (Thermal.*) measures 8e-5
}

TEST(Scenarios, LangmuirWaveOscillates) {
    SimConfig c = defaults("langmuir");
    Simulation sim(c, MPI_COMM_SELF);
    // Over half a plasma period the field energy rises from zero and falls back through a maximum.
    const double wp = std::sqrt(c.density / sim.units().density), dt = c.dt / sim.units().time;
    const int steps = int(kPi / wp / dt);
    std::vector<double> e;
    for (int n = 0; n < steps; ++n) {
        sim.step();
        e.push_back(sim.energies().e);
    }
    ASSERT_TRUE(fields_finite(sim));
    const size_t top = size_t(std::max_element(e.begin(), e.end()) - e.begin());
    std::printf("langmuir defaults, %d steps (half a period): field energy peaks at step %zu of %d\n", steps, top + 1, steps);
    EXPECT_GT(top, size_t(steps / 4));
    EXPECT_LT(top, size_t(3 * steps / 4));
    EXPECT_LT(e.back(), 0.2 * e[top]);
}

}  // namespace
}  // namespace iris::sim
