// Physics validation on one rank: each test runs a scenario and compares a measured rate or
// frequency with the analytic value. Sizes are CI-small on the CPU; IRIS_SIM_TEST_LARGE=1 (the gpu
// label) runs larger grids and more particles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/simulation.h"
#include "sim/units.h"
#include "sim_test_support.h"

namespace iris::sim {
namespace {

using test::large;
using test::scenario_config;

// Internal plasma frequency of the configured electron density (time unit dx/c).
double internal_plasma_frequency(const Simulation& sim) { return std::sqrt(sim.config().density / sim.units().density); }

// Σ E_x(i+½) sin(k x) over the grid: the amplitude of the seeded wave's field.
double wave_projection(Simulation& sim, int mode) {
    const Layout& l = sim.fields().layout;
    std::vector<float> ex = test::owned_component(sim, sim.fields().e, 0);
    const double k = 2 * kPi * mode / sim.config().cells.x;
    double s = 0;
    for (int64_t n = 0; n < l.owned_volume(); ++n) {
        int i = int(n % l.cells.x) + l.lo.x;
        s += ex[size_t(n)] * std::sin(k * (i + 0.5));
    }
    return sim.domain().sum(s);
}

// Angular frequency from the zero crossings of a series sampled every `dt`.
double frequency_from_crossings(const std::vector<double>& v, double dt) {
    std::vector<double> crossings;
    for (size_t i = 1; i < v.size(); ++i)
        if ((v[i - 1] < 0) != (v[i] < 0)) crossings.push_back((double(i - 1) + v[i - 1] / (v[i - 1] - v[i])) * dt);
    if (crossings.size() < 3) return 0;
    double half_period = (crossings.back() - crossings.front()) / double(crossings.size() - 1);
    return kPi / half_period;
}

double langmuir_frequency(SimConfig c, int periods, double* expected_warm, double bz = 0) {
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const double wp = internal_plasma_frequency(sim);
    if (bz != 0) {
        // A uniform B_z (internal units: the electron cyclotron frequency) stays uniform in a periodic box.
        std::vector<float> b(sim.fields().b.size(), 0.0f);
        const int64_t v = sim.fields().layout.volume();
        for (int64_t n = 0; n < v; ++n) b[size_t(2 * v + n)] = float(bz * wp);
        sim.fields().b.upload(b.data(), b.size());
    }
    const double dt = c.dt / sim.units().time;
    int steps = int(periods * 2 * kPi / wp / dt);
    std::vector<double> series;
    for (int n = 0; n < steps; ++n) {
        sim.step();
        series.push_back(wave_projection(sim, int(c.mode)));
    }
    // Bohm–Gross: ω² = ω_p² + 3 k² v_th², v_th² = kT/m (c = 1).
    double k = 2 * kPi * double(c.mode) / c.cells.x;
    double vth2 = c.temperature / kElectronRestEnergyKeV;
    *expected_warm = std::sqrt(wp * wp + 3 * k * k * vth2);
    return frequency_from_crossings(series, dt) / wp;
}

// The Langmuir wave's real frequency (in ωp) for the distribution the load draws: each component of
// u = γβ Gaussian with variance θ = kT/mc², velocities v = u/γ. Longitudinal response of that plasma
// (c = ωp = 1): ε(ω) = 1 − ∫ f(u) (1 + u_y² + u_z²)/γ³ / (ω − k u_x/γ)² d³u (a cold beam gives
// 1 − 1/(γ³(ω − kv)²)); its root is the wave. The few particles near the phase velocity (u_x beyond
// 0.9 of the resonance, 4σ here) are left out: they carry the Landau damping, not the frequency.
double kinetic_langmuir_root(double k, double theta) {
    const double sigma = std::sqrt(theta);
    auto epsilon = [&](double omega) {
        const double v_phase = omega / k;
        const double u_resonance = v_phase < 1 ? v_phase / std::sqrt(1 - v_phase * v_phase) : INFINITY;
        const double ux_max = std::min(0.9 * u_resonance, 12 * sigma), up_max = 12 * sigma;
        const int nx = 1200, np = 400;
        const double hx = 2 * ux_max / nx, hp = up_max / np;
        double integral = 0, mass = 0;
        for (int i = 0; i < nx; ++i) {
            const double ux = -ux_max + (i + 0.5) * hx;
            for (int j = 0; j < np; ++j) {
                const double up = (j + 0.5) * hp;
                const double w = std::exp(-(ux * ux + up * up) / (2 * theta)) * 2 * kPi * up * hx * hp;
                const double gamma = std::sqrt(1 + ux * ux + up * up);
                const double d = omega - k * ux / gamma;
                integral += w * (1 + up * up) / (gamma * gamma * gamma) / (d * d);
                mass += w;
            }
        }
        return 1 - integral / mass;
    };
    double lo = 0.5, hi = 2.0;  // ε < 0 below the root, > 0 above
    for (int n = 0; n < 60; ++n) {
        const double mid = 0.5 * (lo + hi);
        (epsilon(mid) < 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

TEST(Langmuir, KineticRootOfTheLoadedDistribution) {
    // The root above against what it must be: the cold limit, and for kλ_D and θ small the
    // expansion ω² = 1 − (5/2)θ + 3k²θ (the relativistic mass <(1 + u⊥²)/γ³> = 1 − 5θ/2, then
    // Bohm–Gross).
    EXPECT_NEAR(kinetic_langmuir_root(0.5, 1e-10), 1.0, 1e-6);
    const double k = 0.5, theta = 1e-4;  // kλ_D = 0.005
    EXPECT_NEAR(kinetic_langmuir_root(k, theta), std::sqrt(1 - 2.5 * theta + 3 * k * k * theta), 2e-6);
}

TEST(Langmuir, ColdPlasmaOscillatesAtThePlasmaFrequency) {
    SimConfig c = scenario_config("langmuir", {64, 4, 4});
    c.ppc = large() ? 64 : 16;
    double warm = 0;
    double ratio = langmuir_frequency(c, 5, &warm);
    std::printf("cold Langmuir: omega / omega_p = %.5f\n", ratio);
    EXPECT_NEAR(ratio, 1.0, 0.002);  // measured 2e-4 (CPU) and 7e-4 (H100, 64 ppc)
}

TEST(Langmuir, FrequencyIsUniformAlong8192Cells) {
    // A cold wave of 64 wavelengths along 8192 cells, its frequency and amplitude measured in each
    // eighth of the grid. The electrons move at most 5.7e-4 cells a step: far from the origin a
    // position stored as a float32 global coordinate moves in steps of 2^-11 = 4.9e-4 cells there.
    // Cells 10x longer across (a 1D wave, twice the step) and a lattice start (no noise) keep it
    // cheap and clean.
    SimConfig c = scenario_config("langmuir", {8192, 3, 3});
    c.cell[1] = c.cell[2] = 10 * c.cell[0];
    c.ppc = 1;
    c.placement = Placement::lattice;
    c.amplitude = 1e-3;
    c.mode = 64;
    c.shape = 1;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const double wp = internal_plasma_frequency(sim);
    const double dt = c.dt / sim.units().time;
    constexpr int kParts = 8;
    const int steps = int(2.2 * 2 * kPi / wp / dt);  // 2.2 periods: five zero crossings
    const double k = 2 * kPi * c.mode / c.cells.x;
    // The whole field against the leap-frog's cold wave (WarpX's Langmuir check): u^{-½} = u0 sin kx
    // loaded at x⁰ with E⁰ = 0 gives ξⁿ = u0 Δt sin(ωnΔt) / sin(ωΔt) with sin(ωΔt/2) = ω_pΔt/2, and
    // Eⁿ = ω_p² ξⁿ sin(k x) at the E_x points x = i + ½ (internal units).
    const double omega = 2 / dt * std::asin(wp * dt / 2);
    const double e0 = wp * wp * c.amplitude * dt / std::sin(omega * dt);
    double worst = 0;
    std::vector<double> series[kParts];
    for (int n = 0; n < steps; ++n) {
        sim.step();
        std::vector<float> ex = test::owned_component(sim, sim.fields().e, 0);
        double s[kParts] = {0};
        const double phase = std::sin(omega * (n + 1) * dt);
        for (size_t m = 0; m < ex.size(); ++m) {
            const int i = int(m % size_t(c.cells.x));
            const double shape = std::sin(k * (i + 0.5));
            s[i * kParts / c.cells.x] += ex[m] * shape;
            worst = std::max(worst, std::fabs(ex[m] - e0 * phase * shape));
        }
        for (int p = 0; p < kParts; ++p) series[p].push_back(s[p]);
    }
    std::printf("whole field: max |E_x - theory| = %.3g of the amplitude\n", worst / e0);
    EXPECT_LT(worst / e0, 2e-3);  // measured 7.2e-4 (the wave's own nonlinearity k·ξ is 1e-3)
    // With float32 global positions: 1.0003 in the first eighth, 1.0033 from cell 2048, 1.0183 from
    // 4096, the amplitude there 2.5 % low. With cell + offset every eighth reads the same to 1e-5.
    double ratio[kParts], amplitude[kParts];
    for (int p = 0; p < kParts; ++p) {
        ratio[p] = frequency_from_crossings(series[p], dt) / wp;
        amplitude[p] = 0;
        for (double v : series[p]) amplitude[p] = std::max(amplitude[p], std::fabs(v));
        std::printf("cells %4d-%4d: omega / omega_p = %.6f, amplitude %.6g\n", p * c.cells.x / kParts,
                    (p + 1) * c.cells.x / kParts - 1, ratio[p], amplitude[p]);
    }
    // The leap-frog's own cold root: sin(ω Δt/2) = ω_p Δt/2, 1e-4 above ω_p at ω_p Δt = 0.049.
    const double leapfrog = 2 / (wp * dt) * std::asin(wp * dt / 2);
    std::printf("leap-frog root %.6f\n", leapfrog);
    for (int p = 0; p < kParts; ++p) {
        EXPECT_NEAR(ratio[p] / leapfrog, 1.0, 3e-5) << "cells from " << p * c.cells.x / kParts;  // measured 9e-6
        // The eighths agree to the printed digits; the bounds leave room for the order of float sums
        // on another backend, 100x below what float32 global positions gave.
        EXPECT_NEAR(ratio[p] / ratio[0], 1.0, 1e-5) << "cells from " << p * c.cells.x / kParts;
        EXPECT_NEAR(amplitude[p] / amplitude[0], 1.0, 1e-4) << "cells from " << p * c.cells.x / kParts;
    }
}

TEST(Langmuir, WarmPlasmaFollowsTheKineticRoot) {
    // k λ_D = 0.3 (11.9 keV): the thermal correction raises ω by 10 %, the reference is the kinetic
    // root of the loaded distribution (relativistic: 2 % below Bohm–Gross's fluid estimate).
    SimConfig c = scenario_config("langmuir", {64, 4, 4});
    c.ppc = large() ? 256 : 64;
    c.amplitude = 0.05;
    const double k = 2 * kPi / c.cells.x;                  // per x cell
    const double skin = 0.05 / 1.0;                         // langmuir cells are 0.05 c/ω_p
    const double debye = 0.3 / k * skin;                    // in c/ω_p: λ_D ω_p / c = v_th / c
    c.temperature = debye * debye * kElectronRestEnergyKeV;
    double warm = 0;
    double ratio = langmuir_frequency(c, 5, &warm);
    SimConfig probe = c;
    finish_config(probe, 1);
    Simulation sim(probe, MPI_COMM_SELF);
    const double bohm_gross = warm / internal_plasma_frequency(sim);
    const double expected = kinetic_langmuir_root(k / skin, c.temperature / kElectronRestEnergyKeV);
    std::printf("warm Langmuir (%.2f keV): omega / omega_p = %.5f, kinetic root %.5f (Bohm-Gross %.5f)\n", c.temperature,
                ratio, expected, bohm_gross);
    EXPECT_GT(expected, 1.09);
    // Measured 7e-4 from the root (CPU); the issue asks 1 %.
    EXPECT_NEAR(ratio / expected, 1.0, 0.005);
    EXPECT_NEAR((ratio - 1) / (expected - 1), 1.0, 0.05);  // the correction itself
}

TEST(UpperHybrid, MagnetisedPlasmaFollowsTheExtraordinaryMode) {
    // The seeded wave across a uniform B_z with ω_c = ω_p: a cold magnetised plasma's X mode,
    // K²/w² = 1 - (w² - 1) / (w² (w² - 2)) for w = ω/ω_p, K = kc/ω_p, whose lower root is
    // W = w² = ((3 + K²) - sqrt((3 + K²)² - 4 (1 + 2K²))) / 2. It checks the magnetic force inside
    // the self-consistent loop (gather of B, pusher, transverse currents, solver).
    SimConfig c = scenario_config("langmuir", {64, 4, 4});
    double warm = 0;
    double ratio = langmuir_frequency(c, 5, &warm, 1.0);
    const double K = 2 * kPi / c.cells.x / 0.05;  // langmuir cells are 0.05 c/ω_p
    const double b = 3 + K * K;
    const double expected = std::sqrt(0.5 * (b - std::sqrt(b * b - 4 * (1 + 2 * K * K))));
    std::printf("X mode (omega_c = omega_p, kc/omega_p = %.3f): omega / omega_p = %.5f, theory %.5f\n", K, ratio, expected);
    EXPECT_NEAR(ratio / expected, 1.0, 0.005);  // measured 1.7e-3
    EXPECT_GT(std::fabs(ratio - 1.0), 0.2);  // far from the unmagnetised frequency
}

TEST(VacuumLight, PulseMovesAtTheYeeGroupVelocity) {
    // A plane wave packet along x (λ = 10 cells, envelope σ = 40 cells) in a periodic box: the
    // centroid of its energy moves at the numerical group velocity of the Yee scheme,
    // v_g = cos(k dx/2) / cos(ω dt/2) with sin(ω dt/2) = (c dt/dx) sin(k dx/2).
    SimConfig c = scenario_config("thermal", {512, 4, 4});
    c.ppc = 0;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    Fields& f = sim.fields();
    const Layout& l = f.layout;
    const double dt = c.dt / sim.units().time;
    const double k = 2 * kPi / 10.0, sigma = 40.0, x0 = 128.0;
    const double omega = 2 / dt * std::asin(dt * std::sin(k / 2));
    std::vector<float> e(f.e.size(), 0.0f), b(f.b.size(), 0.0f);
    for (int kk = 0; kk < l.extent.z; ++kk)
        for (int j = 0; j < l.extent.y; ++j)
            for (int i = 0; i < l.extent.x; ++i) {
                // E_z at (i, j, k+½) and time 0; B_y at (i+½, j, k+½), also time 0 (both stored at integer steps).
                double xe = i - l.guard, xb = i - l.guard + 0.5;
                double ez = std::exp(-0.5 * std::pow((xe - x0) / sigma, 2)) * std::cos(k * xe);
                // B_y = -E_z for a wave along +x (E×B along +x). Stored B is half a step off the
                // wave's own B; the tiny mismatch launches a backward wave of ~1e-3 amplitude, whose
                // energy (1e-6) does not move the centroid.
                double by = -std::exp(-0.5 * std::pow((xb - x0) / sigma, 2)) * std::cos(k * xb);
                e[size_t(2 * l.volume() + l.index(i, j, kk))] = float(ez);
                b[size_t(1 * l.volume() + l.index(i, j, kk))] = float(by);
            }
    f.e.upload(e.data(), e.size());
    f.b.upload(b.data(), b.size());
    auto centroid = [&]() {
        std::vector<float> ez = test::owned_component(sim, f.e, 2);
        double s = 0, sx = 0;
        for (int64_t n = 0; n < l.owned_volume(); ++n) {
            double w = double(ez[size_t(n)]) * ez[size_t(n)];
            s += w;
            sx += w * double(n % l.cells.x);
        }
        return sx / s;
    };
    std::vector<double> t, x;
    const int steps = 450;  // ~250 cells, staying clear of the periodic wrap
    for (int n = 0; n <= steps; ++n) {
        if (n % 10 == 0 && n >= 50) {
            t.push_back(n * dt);
            x.push_back(centroid());
        }
        if (n < steps) sim.step();
    }
    const double vg = std::cos(k / 2) / std::cos(omega * dt / 2);
    const double measured = test::slope(t, x);
    std::printf("vacuum pulse: group velocity %.5f c, Yee %.5f c\n", measured, vg);
    EXPECT_NEAR(measured / vg, 1.0, 1e-4);  // measured below 1e-5
    EXPECT_GT(std::fabs(measured - 1.0), 0.02);  // the test tells Yee from the exact light speed
}

TEST(Laser, PlaneWavePeakFieldIsA0) {
    // The lwfa laser with a waist far wider than the box, periodic across: a plane wave whose peak
    // field must be a0·m_e·c·ω/e (4.0 TV/m per unit a0 at 0.8 µm) after it left the source sheet.
    SimConfig c = scenario_config("lwfa", {4, 448, 4});
    c.periodic[0] = c.periodic[2] = true;
    c.ppc = 0;
    c.laser.waist = 1.0;
    c.laser.a0 = 2.0;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const Layout& l = sim.fields().layout;
    double peak = 0;
    for (int n = 0; n < 700; ++n) {
        sim.step();
        if (n % 5) continue;
        std::vector<float> ex = test::owned_component(sim, sim.fields().e, 0);
        // Only past the source plane and clear of the far absorber.
        for (int64_t m = 0; m < l.owned_volume(); ++m) {
            int j = int((m / l.cells.x) % l.cells.y);
            if (j > 40 && j < c.cells.y - 48) peak = std::max(peak, double(std::fabs(ex[size_t(m)])));
        }
    }
    const double omega = 2 * kPi * kSpeedOfLight / c.laser.wavelength;
    const double expected = c.laser.a0 * kElectronMass * kSpeedOfLight * omega / kElementaryCharge;
    const double measured = peak * sim.units().efield;
    std::printf("laser: peak E_x %.4g V/m, a0 m_e c omega / e = %.4g V/m\n", measured, expected);
    EXPECT_NEAR(measured / expected, 1.0, 0.003);  // measured 4e-4 (with the 32-cell absorber of then)
}

// The largest |E_z| that comes back from the open y boundaries: a packet of E_z (λ = 12 cells,
// σ = 12 cells, uniform across x and z, B = 0) in the middle of a 3 x 192 x 3 box open along y splits
// into two halves of amplitude ½ running to either layer; once both are inside, whatever the
// interior holds is what the layers sent back. Returns it over the incident ½. (The box is small
// enough for the kernels to run on the calling thread: an OpenMP region per kernel would cost more
// than the work on a loaded machine.)
double reflected_amplitude(AbsorberKind kind, int layers_wanted = -1) {
    SimConfig c = scenario_config("thermal", {3, 192, 3});
    c.ppc = 0;
    c.absorber_cells = layers_wanted;
    c.periodic[1] = false;
    c.absorber = kind;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    Fields& f = sim.fields();
    const Layout& l = f.layout;
    const double k = 2 * kPi / 12.0, sigma = 12.0, y0 = 96.0;
    std::vector<float> e(f.e.size(), 0.0f);
    for (int kk = 0; kk < l.extent.z; ++kk)
        for (int j = 0; j < l.extent.y; ++j)
            for (int i = 0; i < l.extent.x; ++i) {
                const double y = j - l.guard;  // E_z at (i, j, k+½)
                e[size_t(2 * l.volume() + l.index(i, j, kk))] = float(std::exp(-0.5 * std::pow((y - y0) / sigma, 2)) * std::cos(k * y));
            }
    f.e.upload(e.data(), e.size());
    const double cells_per_step = c.dt * kSpeedOfLight / c.cell[1];
    const int layers = c.absorber_layers.y;
    // Both halves inside their layers: 6σ past the inner faces (their tails there are 1.5e-8).
    const int entered = int((y0 - layers + 6 * sigma) / cells_per_step);
    double worst = 0;
    for (int n = 0; n < entered + 150; ++n) {
        sim.step();
        if (n < entered) continue;
        std::vector<float> ez = test::owned_component(sim, f.e, 2);
        for (int64_t m = 0; m < l.owned_volume(); ++m) {
            const int j = int((m / l.cells.x) % l.cells.y);
            if (j >= layers + 4 && j < l.cells.y - layers - 4) worst = std::max(worst, double(std::fabs(ez[size_t(m)])));
        }
    }
    return worst / 0.5;
}

TEST(Absorber, PmlReflectsBelow1e4AtNormalIncidence) {
    // The default absorber against the exponential damping it replaced (kept as --absorber damping):
    // 32 layers reach the 1e-4 of PIConGPU's test; the 16 the grid gets by default here send back
    // 5e-4, 20 times less than damping of the same thickness.
    const double thick = reflected_amplitude(AbsorberKind::pml, 32);
    const double pml = reflected_amplitude(AbsorberKind::pml), damping = reflected_amplitude(AbsorberKind::damping);
    std::printf("absorbers at normal incidence (lambda = 12 cells): reflected amplitude PML %.3g (32 layers), %.3g (16), "
                "damping %.3g (16)\n", thick, pml, damping);
    EXPECT_LT(thick, 1e-4);  // measured 1.3e-5
    EXPECT_LT(pml, 1.5e-3);  // measured 5.4e-4
    EXPECT_LT(pml, 0.1 * damping);
}

// |Σ_x B_z(x + ½) e^{-i k_m (x + ½)}| over the grid for modes m = 1 .. modes: the filaments' modes
// along x (B_z of the currents J_y(x)), averaged over y and z.
std::vector<double> bz_modes(Simulation& sim, int modes) {
    const Layout& l = sim.fields().layout;
    std::vector<float> bz = test::owned_component(sim, sim.fields().b, 2);
    std::vector<double> column(size_t(l.cells.x), 0.0);
    for (int64_t n = 0; n < l.owned_volume(); ++n) column[size_t(n % l.cells.x)] += bz[size_t(n)];
    std::vector<double> out;
    for (int m = 1; m <= modes; ++m) {
        const double k = 2 * kPi * m / l.cells.x;
        double re = 0, im = 0;
        for (int i = 0; i < l.cells.x; ++i) {
            re += column[size_t(i)] * std::cos(k * (i + 0.5));
            im -= column[size_t(i)] * std::sin(k * (i + 0.5));
        }
        out.push_back(std::hypot(re, im));
    }
    return out;
}

// The growth rate of one mode's amplitude A(t): ln A fitted from where it last lay below a
// hundredth of its maximum to where it first reaches a fifth of it (the linear phase, above the
// particles' noise and before saturation).
double mode_growth_rate(const std::vector<double>& t, const std::vector<double>& a) {
    const size_t top = size_t(std::max_element(a.begin(), a.end()) - a.begin());
    size_t first = 0;
    for (size_t i = 0; i < top; ++i)
        if (a[i] < 0.01 * a[top]) first = i + 1;
    std::vector<double> x, y;
    for (size_t i = first; i < top && a[i] < 0.2 * a[top]; ++i) {
        x.push_back(t[i]);
        y.push_back(std::log(a[i]));
    }
    return x.size() < 3 ? 0 : test::slope(x, y);
}

TEST(Weibel, EachFilamentModeGrowsAtItsColdFluidRate) {
    // Cold-fluid filamentation of two symmetric beams ±β0 (total density n), mode by mode:
    // Γ⁴ + Γ²(k²c² + ω_p²/γ0³) = ω_p² β0² k²c²/γ0, tending to β0 ω_p/√γ0 at large k (0.465 at
    // β0 = 0.5, where β0/γ0^{3/2} would be 0.403). Each mode k_m = 2π m/L along x is fitted alone
    // (the total B energy mixes modes growing at different rates, and read 14 % low). The beams
    // must stay cold: at 0.1 c/ω_p cells the finite-grid instability heats them to k·v_th ≈ Γ/3;
    // at 0.05 c/ω_p with one binomial pass it does not reach these modes.
    const double skin = kSpeedOfLight / plasma_frequency(1e25);
    SimConfig c = scenario_config("weibel", Int3{128, 4, 4});
    for (double& d : c.cell) d = 0.05 * skin;
    c.temperature = 0.01;
    c.smoothing = 1;
    c.ppc = large() ? 128 : 32;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const double wp = internal_plasma_frequency(sim), dt = c.dt / sim.units().time;
    const int modes = 4;
    std::vector<double> t;
    std::vector<std::vector<double>> amplitude(modes);
    for (int n = 0; n < 650; ++n) {
        sim.step();
        t.push_back(sim.step_index() * dt * wp);
        std::vector<double> a = bz_modes(sim, modes);
        for (int m = 0; m < modes; ++m) amplitude[size_t(m)].push_back(a[size_t(m)]);
    }
    const double gamma0 = 1 / std::sqrt(1 - c.drift * c.drift), b2 = c.drift * c.drift;
    const double length = c.cells.x * c.cell[0] / skin;  // in c/ω_p
    for (int m = 2; m <= modes; ++m) {
        const double k = 2 * kPi * m / length, p = k * k + 1 / (gamma0 * gamma0 * gamma0);
        const double expected = std::sqrt(0.5 * (-p + std::sqrt(p * p + 4 * b2 * k * k / gamma0)));
        const double measured = mode_growth_rate(t, amplitude[size_t(m - 1)]);
        std::printf("Weibel mode %d (k c/omega_p %.2f): growth rate %.4f omega_p, cold fluid %.4f\n", m, k, measured, expected);
        // Mode 2, two wavelengths across the box and the slowest to grow, leaves the particles'
        // noise last and is driven by the faster modes' beat before it has grown three e-folds: its
        // fit moves with the noise, +3.6 % at 32 ppc and -6.9 % at 128 ppc (the same on CPU and GPU),
        // against -0.5 to -3 % for modes 3 and 4 at either.
        EXPECT_NEAR(measured / expected, 1.0, m == 2 ? 0.10 : 0.05);
    }
}

// The ESKHI of a step shear ±β0 c along y between cold slabs of electron density n (ions streaming
// with them, too heavy to answer): with ω = iΓ the cold-fluid dispersion ε(ω − k v0) + ε(ω + k v0) = 0,
// ε(Ω) = 1 − ω_p²/(γ0³ Ω²), is, for s = Γ² + (k v0)², γ0³ s² + s − 2 (k v0)² = 0 (docs/SIMULATION.md):
// Γ_max = ω_p / (√8 γ0^{3/2}) at k v0 = √(3/8) γ0^{-3/2} ω_p. In units of ω_p and c/ω_p.
double eskhi_rate(double k, double beta) {
    const double g3 = std::pow(1 / (1 - beta * beta), 1.5), x = k * beta * k * beta;
    const double s = (-1 + std::sqrt(1 + 8 * g3 * x)) / (2 * g3);
    return s > x ? std::sqrt(s - x) : 0.0;
}

// |B̂_z(k_m)| of modes m = 1 .. modes along the flow (y), summed in quadrature over x (the mode lives
// at both shear layers, with either sign) and averaged over z: k_y ≠ 0 alone, not the interface's
// own k_y = 0 field, which carries most of the B energy.
std::vector<double> flow_modes(Simulation& sim, int modes) {
    const Layout& l = sim.fields().layout;
    std::vector<float> bz = test::owned_component(sim, sim.fields().b, 2);
    std::vector<double> out(size_t(modes), 0.0);
    for (int m = 1; m <= modes; ++m) {
        const double k = 2 * kPi * m / l.cells.y;
        double power = 0;
        for (int i = 0; i < l.cells.x; ++i) {
            double re = 0, im = 0;
            for (int kk = 0; kk < l.cells.z; ++kk)
                for (int j = 0; j < l.cells.y; ++j) {
                    const double v = bz[size_t(i + int64_t(l.cells.x) * (j + int64_t(l.cells.y) * kk))];
                    re += v * std::cos(k * (j + 0.5));
                    im -= v * std::sin(k * (j + 0.5));
                }
            power += re * re + im * im;
        }
        out[size_t(m - 1)] = std::sqrt(power) / l.cells.z;
    }
    return out;
}

struct EskhiRun {
    double k = 0, measured = 0, expected = 0;
};

// The scenario's KHI at drift β (0.1 c/ω_p cells, 0.1 keV) with Ly = two wavelengths of the fastest
// mode: mode 2 is that mode, fitted alone.
EskhiRun eskhi_run(double beta, int nx, int ppc, int steps) {
    const double g = 1 / std::sqrt(1 - beta * beta);
    const double k_max = std::sqrt(3.0 / 8.0) / (beta * std::pow(g, 1.5));
    const int ny = int(std::lround(2 * (2 * kPi / k_max) / 0.1));
    SimConfig c = scenario_config("khi", Int3{nx, ny, 3});
    c.drift = beta;
    c.ppc = ppc;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const double wp = internal_plasma_frequency(sim), dt = c.dt / sim.units().time;
    std::vector<double> t, a;
    for (int n = 0; n < steps; ++n) {
        sim.step();
        t.push_back(sim.step_index() * dt * wp);
        a.push_back(flow_modes(sim, 2)[1]);
    }
    EskhiRun r;
    r.k = 2 * kPi * 2 / (ny * 0.1);
    r.measured = mode_growth_rate(t, a);
    r.expected = eskhi_rate(r.k, beta);
    std::printf("ESKHI beta0 %.2f (%dx%dx3, %d ppc): mode k c/omega_p %.3f grows at %.4f omega_p, cold fluid %.4f "
                "(Gamma_max %.4f; 1/(sqrt 8 gamma0) would be %.4f)\n",
                beta, nx, ny, ppc, r.k, r.measured, r.expected, 1 / (std::sqrt(8.0) * std::pow(g, 1.5)), 1 / (std::sqrt(8.0) * g));
    return r;
}

TEST(KelvinHelmholtz, FastestModeAlongTheFlowGrowsAtTheESKHIRate) {
    // Two drifts, each fastest mode against its cold-fluid rate Γ ∝ γ0^{-3/2} (the γ0^{-1} an
    // earlier test assumed is 7 % higher at 0.5, 18 % at 0.7). Measured: −3.1 % at β0 0.5 and −8.6 %
    // at 0.7 (CPU and GPU alike, 4 ppc; the 0.7 slabs are 32 cells, 1.7/k, so the two shear layers'
    // modes overlap); at the device's size (16 ppc, slabs twice as wide) −6.7 % and +3.2 %. The
    // ratio of the two rates moves as much (−5.6 %, +10.7 %), so it is printed, not asserted: a
    // resolution study (finer cells, a quiet start) is what would pin the exponent. At β0 ≤ 0.3 the
    // surface mode, β0 c/(0.6 ω_p) deep, spans too few 0.1 c/ω_p cells (−9 % at 0.3, half at 0.2).
    EskhiRun mid = eskhi_run(0.5, large() ? 96 : 48, large() ? 16 : 4, large() ? 700 : 500);
    EskhiRun fast = eskhi_run(0.7, large() ? 128 : 64, large() ? 16 : 4, large() ? 1000 : 800);
    EXPECT_NEAR(mid.measured / mid.expected, 1.0, 0.15);
    EXPECT_NEAR(fast.measured / fast.expected, 1.0, 0.15);
    std::printf("ESKHI: Gamma(0.7) / Gamma(0.5) = %.4f, cold fluid %.4f (with gamma0^-1: %.4f)\n", fast.measured / mid.measured,
                fast.expected / mid.expected, std::sqrt((1 - 0.49) / (1 - 0.25)));
}

TEST(Thermal, TotalEnergyIsConservedOver1000Steps) {
    SimConfig c = scenario_config("thermal", large() ? Int3{64, 64, 64} : Int3{16, 8, 8});
    c.ppc = large() ? 16 : 8;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const double start = sim.energies().total();
    double worst = 0;
    for (int n = 1; n <= 1000; ++n) {
        sim.step();
        if (n % 100 == 0) worst = std::max(worst, std::fabs(sim.energies().total() / start - 1));
    }
    std::printf("thermal plasma: largest relative change of the total energy over 1000 steps %.3g\n", worst);
    EXPECT_LT(worst, 3e-4);  // measured 7.8e-5 (CPU) and 4.4e-5 (H100)
}

}  // namespace
}  // namespace iris::sim
