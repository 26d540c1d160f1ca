// The laser-wakefield scenario as a user runs it: `--scenario lwfa` at its defaults (the demo's
// grid, open transverse boundaries with their absorbers, the moving window), checked against theory
// derived for the case loaded (docs/SIMULATION.md, "The laser-wakefield scenario"): the pulse's
// group velocity in vacuum and in the plasma, its steady place in the moving window while the plasma
// streams through, and the linear wake's wavelength and amplitude. The gpu label (IRIS_SIM_TEST_LARGE)
// adds the nonlinear bubble at the thesis's size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "sim/simulation.h"
#include "sim/units.h"
#include "sim_test_support.h"

namespace iris::sim {
namespace {

using test::large;

SimConfig lwfa(double a0) {
    SimConfig c;
    apply_scenario_defaults("lwfa", c);
    c.backend = test::backend();
    c.quiet = true;
    c.laser.a0 = a0;
    return c;
}

// Σ over x and z of E² + B² per window y cell (internal units): the pulse's energy along y.
std::vector<double> energy_along_y(Simulation& sim) {
    const Layout& l = sim.fields().layout;
    std::vector<double> profile(size_t(l.cells.y), 0.0);
    for (const Buffer<float>* field : {&sim.fields().e, &sim.fields().b})
        for (int c = 0; c < 3; ++c) {
            std::vector<float> v = test::owned_component(sim, *field, c);
            for (int64_t n = 0; n < l.owned_volume(); ++n) profile[size_t((n / l.cells.x) % l.cells.y)] += double(v[size_t(n)]) * v[size_t(n)];
        }
    return profile;
}

// The energy-weighted centre of `profile` over [lo, hi) (window y cells).
double centroid(const std::vector<double>& profile, int lo, int hi) {
    double s = 0, sy = 0;
    for (int j = std::max(lo, 0); j < std::min<int>(hi, int(profile.size())); ++j) {
        s += profile[size_t(j)];
        sy += profile[size_t(j)] * (j + 0.5);
    }
    return s > 0 ? sy / s : -1;
}

// A scalar derived field of the simulation on the host, owned cells, x fastest.
std::vector<float> owned_field(Simulation& sim, const std::string& name) {
    FieldRef f = sim.field(name);
    const Layout& l = sim.fields().layout;
    std::vector<float> all(size_t(l.volume()));
    detail::copy(Backend::cpu, all.data(), sim.config().backend, f.data, all.size() * sizeof(float));
    std::vector<float> out(size_t(l.owned_volume()));
    for (int64_t n = 0; n < l.owned_volume(); ++n) out[size_t(n)] = all[size_t(l.owned_index(n))];
    return out;
}

// Electron density over its unperturbed value on the axis: the mean of the four cells around it.
std::vector<double> axis_density(Simulation& sim, double n0_internal) {
    const Layout& l = sim.fields().layout;
    std::vector<float> rho = owned_field(sim, "electrons_charge_density");
    std::vector<double> out(size_t(l.cells.y));
    const int i0 = l.cells.x / 2 - 1, k0 = l.cells.z / 2 - 1;
    for (int j = 0; j < l.cells.y; ++j) {
        double s = 0;
        for (int k = k0; k <= k0 + 1; ++k)
            for (int i = i0; i <= i0 + 1; ++i) s += rho[size_t(i + int64_t(l.cells.x) * (j + int64_t(l.cells.y) * k))];
        out[size_t(j)] = -0.25 * s / n0_internal;  // ρ_e = -e n: the density over n0
    }
    return out;
}

// The plasma's internal frequency and the laser's, and their ratio's group velocity on the Yee grid:
// the leap-frog's Ω = (2/dt) sin(ω dt/2) and K = (2/dy) sin(k dy/2) obey Ω² = ωp² + K² along y, so
// v_g = dω/dk = (K/Ω) cos(k dy/2) / cos(ω dt/2) (c = 1; ωp = 0 is the vacuum's Yee value).
// A beam of waist w0 is a spread of directions: its field's angular spectrum exp(-k⊥²w0²/4) has
// <k⊥²> = 2/w0² over both transverse axes, so its energy moves along y at v_g <cos θ> =
// v_g (1 - 1/(k w0)²) with k = √(ω² - ωp²)/c (0.7 % below v_g at the lwfa waist).
struct Dispersion {
    double omega, wp, dt, dy, waist;
    double group_velocity() const {
        const double big_omega = 2 / dt * std::sin(omega * dt / 2);
        const double big_k = std::sqrt(big_omega * big_omega - wp * wp);
        const double k = 2 / dy * std::asin(big_k * dy / 2);
        return big_k / big_omega * std::cos(k * dy / 2) / std::cos(omega * dt / 2);
    }
    double beam_velocity() const {
        const double k = std::sqrt(omega * omega - wp * wp);
        return group_velocity() * (1 - 1 / (k * k * waist * waist));
    }
};

Dispersion dispersion_of(const Simulation& sim, bool plasma) {
    const SimConfig& c = sim.config();
    const Units& u = sim.units();
    Dispersion d;
    d.omega = 2 * kPi * kSpeedOfLight / c.laser.wavelength * u.time;
    d.wp = plasma ? std::sqrt(c.density / u.density) : 0.0;
    d.dt = c.dt / u.time;
    d.dy = c.cell[1] / u.length;
    d.waist = c.laser.waist / u.length;
    return d;
}

// The pulse's centroid (y, internal length) against time while it crosses the box between the
// source and the front absorber, after it has left the sheet whole; returns the fitted velocity.
double pulse_velocity(Simulation& sim, double from_y, double to_y) {
    const SimConfig& c = sim.config();
    const double dy = c.cell[1] / sim.units().length, dt = c.dt / sim.units().time;
    const int lo = c.absorber_layers.y + 8, hi = c.cells.y - c.absorber_layers.y;
    std::vector<double> t, y;
    for (int n = 0; n < 2000; ++n) {
        sim.step();
        if (sim.step_index() % 5) continue;
        double at = centroid(energy_along_y(sim), lo, hi) * dy;
        if (at > to_y) break;
        if (sim.time() > laser_end_time(c.laser) && at > from_y) {
            t.push_back(double(sim.step_index()) * dt);
            y.push_back(at);
        }
    }
    EXPECT_GE(t.size(), 10u) << "the pulse was not tracked across the box";
    return test::slope(t, y);
}

TEST(LaserWakefield, PulseTravelsAtTheGroupVelocityInVacuumAndInThePlasma) {
    // The lwfa pulse at a0 = 0.1 (linear optics) through the open box at the demo's size, once in
    // vacuum and once in a uniform plasma of the scenario's density filling the box: its energy
    // centroid moves at the group velocity c·√(1 − ωp²/ω²), corrected for the Yee grid and for the
    // beam's spread of directions (Dispersion). One particle per cell: a cold plasma on the lattice
    // is a fluid for a linear pulse.
    double measured[2], expected[2];
    for (int plasma = 0; plasma < 2; ++plasma) {
        SimConfig c = lwfa(0.1);
        c.ppc = plasma ? 1 : 0;
        c.plasma_start = 0;
        c.plasma_ramp = 0;
        finish_config(c, 1);
        Simulation sim(c, MPI_COMM_SELF);
        const double dy = c.cell[1] / sim.units().length;
        // From 2 µm past the source to where its front (3σ of the energy ahead) meets the front absorber.
        const double sigma_energy = c.laser.duration * kSpeedOfLight / sim.units().length;
        const double from = laser_plane_y(c) / sim.units().length + 2e-6 / sim.units().length;
        const double to = (c.cells.y - c.absorber_layers.y) * dy - 3 * sigma_energy;
        measured[plasma] = pulse_velocity(sim, from, to);
        const Dispersion d = dispersion_of(sim, plasma);
        expected[plasma] = d.beam_velocity();
        std::printf("lwfa pulse in %s: energy velocity %.5f c, theory %.5f c (Yee group velocity %.5f c, continuum %.5f c)\n",
                    plasma ? "plasma" : "vacuum", measured[plasma], expected[plasma], d.group_velocity(),
                    std::sqrt(1 - d.wp * d.wp / (d.omega * d.omega)));
        // Measured within 0.05 % (vacuum) and 0.2 % (plasma: its electrons' share of the energy is
        // not in E² + B²); the bound is 3 %.
        EXPECT_NEAR(measured[plasma] / expected[plasma], 1.0, 0.006);
    }
    // The plasma's slowing (2.9 % at 1e20 cm^-3) is resolved, not lost in the tolerance (measured
    // within 5 %).
    EXPECT_NEAR((measured[0] - measured[1]) / (expected[0] - expected[1]), 1.0, 0.15);
}

// The laser's own field on the axis, E_x² summed over the four cells around it, per window y: the
// wake's fields vanish there by symmetry (its radial field) or lie along y, so this follows the pulse.
std::vector<double> laser_on_axis(Simulation& sim) {
    const Layout& l = sim.fields().layout;
    std::vector<float> ex = test::owned_component(sim, sim.fields().e, 0);
    std::vector<double> out(size_t(l.cells.y), 0.0);
    const int i0 = l.cells.x / 2 - 1, k0 = l.cells.z / 2 - 1;
    for (int j = 0; j < l.cells.y; ++j)
        for (int k = k0; k <= k0 + 1; ++k)
            for (int i = i0; i <= i0 + 1; ++i) {
                double v = ex[size_t(i + int64_t(l.cells.x) * (j + int64_t(l.cells.y) * k))];
                out[size_t(j)] += v * v;
            }
    return out;
}

// Where a species' density, averaged over the cells between the absorbers beyond `radius` cells
// from the axis, first reaches half its full value: the plasma's up-ramp as the window sees it
// (window y cells, interpolated).
double ramp_position(Simulation& sim, const std::string& species, double n0_internal, int radius) {
    const Layout& l = sim.fields().layout;
    const SimConfig& c = sim.config();
    std::vector<float> rho = owned_field(sim, species + "_charge_density");
    const double sign = sim.find_species(species)->charge() < 0 ? -1 : 1;
    std::vector<double> mean(size_t(l.cells.y), 0.0);
    const double cx = 0.5 * l.cells.x, cz = 0.5 * l.cells.z;
    for (int j = 0; j < l.cells.y; ++j) {
        double s = 0;
        int n = 0;
        for (int k = c.absorber_layers.z; k < l.cells.z - c.absorber_layers.z; ++k)
            for (int i = c.absorber_layers.x; i < l.cells.x - c.absorber_layers.x; ++i) {
                if (std::hypot(i + 0.5 - cx, k + 0.5 - cz) < radius) continue;
                s += rho[size_t(i + int64_t(l.cells.x) * (j + int64_t(l.cells.y) * k))];
                ++n;
            }
        mean[size_t(j)] = sign * s / n / n0_internal;
    }
    for (int j = 1; j < l.cells.y; ++j)
        if (mean[size_t(j)] >= 0.5) return j - 1 + (0.5 - mean[size_t(j - 1)]) / (mean[size_t(j)] - mean[size_t(j - 1)]) + 0.5;
    return -1;
}

// Least squares of y = a + b cos(k x) + c sin(k x) over k: the best k and its amplitude √(b² + c²).
struct SineFit {
    double k = 0, amplitude = 0;
};
SineFit fit_sine(const std::vector<double>& x, const std::vector<double>& y, double k_lo, double k_hi) {
    SineFit best;
    double best_residual = INFINITY;
    for (int n = 0; n <= 4000; ++n) {
        const double k = k_lo + (k_hi - k_lo) * n / 4000.0;
        // Normal equations of the three basis functions.
        double m[3][4] = {};
        for (size_t i = 0; i < x.size(); ++i) {
            const double f[3] = {1, std::cos(k * x[i]), std::sin(k * x[i])};
            for (int r = 0; r < 3; ++r) {
                for (int q = 0; q < 3; ++q) m[r][q] += f[r] * f[q];
                m[r][3] += f[r] * y[i];
            }
        }
        for (int p = 0; p < 3; ++p)
            for (int r = p + 1; r < 3; ++r) {
                const double f = m[r][p] / m[p][p];
                for (int q = p; q < 4; ++q) m[r][q] -= f * m[p][q];
            }
        double coef[3];
        for (int r = 2; r >= 0; --r) {
            double v = m[r][3];
            for (int q = r + 1; q < 3; ++q) v -= m[r][q] * coef[q];
            coef[r] = v / m[r][r];
        }
        double residual = 0;
        for (size_t i = 0; i < x.size(); ++i) {
            const double e = y[i] - coef[0] - coef[1] * std::cos(k * x[i]) - coef[2] * std::sin(k * x[i]);
            residual += e * e;
        }
        if (residual < best_residual) best_residual = residual, best = {k, std::hypot(coef[1], coef[2])};
    }
    return best;
}

// Where the pulse's energy centroid is at time t (internal units, lab frame y): it leaves the sheet
// at the pulse's peak time and moves at the local energy velocity of the density profile.
double pulse_peak_at(const Simulation& sim, double t) {
    const SimConfig& c = sim.config();
    const Units& u = sim.units();
    Dispersion d = dispersion_of(sim, true);
    const double wp_full = d.wp, start = c.plasma_start / u.length, ramp = c.plasma_ramp / u.length;
    double y = laser_plane_y(c) / u.length, time = laser_peak_time(c.laser) / u.time;
    const double step = 0.01 * d.dt;
    for (; time < t; time += step) {
        const double profile = y < start ? 0 : (ramp <= 0 || y >= start + ramp ? 1 : (y - start) / ramp);
        d.wp = wp_full * std::sqrt(profile);
        y += d.beam_velocity() * step;
    }
    return y;
}

TEST(LaserWakefield, MovingWindowFollowsThePulseAndTheLinearWakeBehindIt) {
    // The scenario as the demo runs it (-m, the defaults' plasma and geometry) at a0 = 0.2, where the
    // wake is linear; one particle per cell (a cold plasma on the lattice is a fluid for it).
    // 1. The window starts when the pulse's peak, moving at the local group velocity, is where
    //    --move-point puts it; the pulse then slips back only by what its velocity lacks of c.
    // 2. The plasma streams through: its (immobile) ions' up-ramp moves back a cell per window cell,
    //    and the electrons stay with them.
    // 3. Behind the pulse the on-axis density oscillates at ωp with its driver's velocity: the
    //    wavelength is 2π v_g/ωp (3 % below 2πc/ωp), the amplitude that of linear theory for the
    //    Gaussian pulse and beam (docs/SIMULATION.md): δn/n0 = (√π/4) a0² kp L (1 + 8/(kp w)²)
    //    exp(-kp² L²/4), L = √2 c τ (τ: the intensity's σ), a0 and w the beam's where it drove the wake.
    SimConfig c = lwfa(0.2);
    c.moving_window = true;
    c.ppc = 1;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const Units& u = sim.units();
    const double n0 = c.density / u.density;
    const double dy = c.cell[1] / u.length, dt = c.dt / u.time;
    const double start = window_start_time(c) / u.time;
    const Dispersion d = dispersion_of(sim, true);
    while (sim.step_index() * dt < start) sim.step();
    const int lo = c.absorber_layers.y, hi = c.cells.y - c.absorber_layers.y;
    auto pulse_at = [&] { return centroid(energy_along_y(sim), lo, hi); };
    const double pulse0 = pulse_at();
    const double predicted0 = pulse_peak_at(sim, sim.step_index() * dt) / dy - sim.window_offset().y;
    std::printf("lwfa window starts at step %llu: the pulse's centroid at cell %.2f, predicted %.2f (move point %.2f)\n",
                (unsigned long long)sim.step_index(), pulse0, predicted0, c.move_point * c.cells.y);
    // Measured within 0.2 cells (the energy velocity of test 1, through vacuum, ramp and plasma).
    EXPECT_NEAR(pulse0, predicted0, 1.0);
    // The linear wake where the up-ramp has just left the window (the plasma behind the pulse is
    // uniform, the beam still near its focus), from past the rear absorber to 1.5 L behind the pulse.
    auto check_wake = [&] {
        std::vector<double> density = axis_density(sim, n0);
        const double L = std::sqrt(2.0) * c.laser.duration * kSpeedOfLight / u.length;  // internal lengths
        const double pulse = pulse_at() * dy;
        std::vector<double> x, y;
        for (int j = c.absorber_layers.y + 8; (j + 0.5) * dy < pulse - 1.5 * L; ++j) {
            x.push_back((j + 0.5) * dy);
            y.push_back(density[size_t(j)] - 1);
        }
        const double kp = d.wp, v = d.group_velocity();  // c = 1
        if (x.size() < 2 || x.back() - x.front() < 1.5 * 2 * kPi * v / kp) {
            ADD_FAILURE() << "fewer than 1.5 plasma wavelengths behind the pulse";
            return;
        }
        SineFit fit = fit_sine(x, y, 0.7 * kp, 1.3 * kp);
        const double wavelength = 2 * kPi / fit.k, expected_wavelength = 2 * kPi * v / kp;
        // The beam where this part of the wake was driven (lab y = window y + offset): its radius, and
        // a0 scaled by the focusing (w0/w) and by entering the plasma (energy flux: E² v_g constant).
        const double offset = sim.window_offset().y * dy, focus = c.laser.focus / u.length, w0 = c.laser.waist / u.length;
        const double rayleigh = kPi * w0 * w0 / (c.laser.wavelength / u.length);
        double expected_amplitude = 0;
        for (double at : x) {
            const double z = (at + offset - focus) / rayleigh, w = w0 * std::sqrt(1 + z * z);
            const double a2 = c.laser.a0 * c.laser.a0 * (w0 * w0) / (w * w) / v;
            expected_amplitude += std::sqrt(kPi) / 4 * a2 * kp * L * (1 + 8 / (kp * kp * w * w)) * std::exp(-kp * kp * L * L / 4);
        }
        expected_amplitude /= double(x.size());
        std::printf("linear wake (a0 %.2f, %zu cells behind the pulse): wavelength %.4f um, 2 pi v_g/omega_p %.4f um "
                    "(2 pi c/omega_p %.4f um); amplitude dn/n0 %.4f, linear theory %.4f\n",
                    c.laser.a0, x.size(), wavelength * u.length * 1e6, expected_wavelength * u.length * 1e6,
                    2 * kPi / kp * u.length * 1e6, fit.amplitude, expected_amplitude);
        // Measured within 1.1 % and 12 % (a0 there 1-3 % below the nominal focusing); the issue asks
        // 5 % of 2πc/ωp and 20 %.
        EXPECT_NEAR(wavelength / expected_wavelength, 1.0, 0.03);
        EXPECT_NEAR(fit.amplitude / expected_amplitude, 1.0, 0.2);
    };
    const double ions0 = ramp_position(sim, "ions", n0, 0);
    const int offset0 = sim.window_offset().y;
    double worst = 0, last = pulse0;
    const int ramp_end = int(std::ceil((c.plasma_start + c.plasma_ramp) / c.cell[1]));
    bool ramp_checked = false;
    // Hundreds of steps.
    const uint64_t first = sim.step_index();
    bool wake_checked = false;
    while (!wake_checked || sim.step_index() < first + 300) {
        sim.step();
        if (!wake_checked && sim.window_offset().y >= ramp_end + 10) {
            check_wake();
            wake_checked = true;
        }
        if (!ramp_checked && sim.window_offset().y >= offset0 + 20) {
            const double ions1 = ramp_position(sim, "ions", n0, 0), moved = sim.window_offset().y - offset0;
            std::printf("lwfa window moved %.0f cells: the ions' ramp from cell %.2f to %.2f\n", moved, ions0, ions1);
            EXPECT_NEAR(ions1, ions0 - moved, 0.01);
            ramp_checked = true;
        }
        if (sim.step_index() % 20) continue;
        const double expected = pulse0 - (1 - d.beam_velocity()) * (sim.step_index() * dt - start) / dy;
        last = pulse_at();
        worst = std::max(worst, std::fabs(last - expected));
    }
    std::printf("lwfa pulse over %llu steps in the moving window: from cell %.1f to %.1f, at most %.2f cells from the slip (1 - v/c)\n",
                (unsigned long long)(sim.step_index() - first), pulse0, last, worst);
    EXPECT_LT(worst, 2.0);  // measured 0.8 cells over 300 steps (14 um); the issue asks "a few cells"
    const double electrons = double(sim.find_species("electrons")->count()), ions = double(sim.find_species("ions")->count());
    std::printf("lwfa window: %.0f electrons, %.0f ions\n", electrons, ions);
    EXPECT_NEAR(electrons / ions, 1.0, 1e-3);
}

TEST(LaserWakefield, NonlinearBubbleHasTheRadiusOfLuEtAl) {
    // The bubble regime at the thesis's size (256 x 1024 x 256, the device): a0 = 4 matched to the
    // plasma (kp w0 = 2√a0, Lu et al. 2007), 5e25 m^-3 (λp = 4.7 µm), cτ_FWHM about 2R/3. Behind the
    // pulse the electrons are blown out of a cavity of radius R ≈ 2√a0/kp = 3 µm (within 25 %);
    // electrons that the bubble traps ride its back at γ above the wake's γφ = ω/ωp (printed).
    if (!large()) GTEST_SKIP() << "the thesis's size: on the device (IRIS_SIM_TEST_LARGE=1)";
    SimConfig c = lwfa(4.0);
    c.cells = {256, 1024, 256};
    c.cell[0] = c.cell[2] = 0.1e-6;
    c.cell[1] = 0.05e-6;
    c.density = 5.03e25;
    c.ppc = 1;
    c.laser.duration = 3e-15;
    c.laser.waist = 3e-6;
    c.plasma_start = 2e-6;
    c.plasma_ramp = 2e-6;
    c.laser.focus = c.plasma_start + c.plasma_ramp;
    c.moving_window = true;
    finish_config(c, 1);
    Simulation sim(c, MPI_COMM_SELF);
    const Units& u = sim.units();
    const double kp = plasma_frequency(c.density) / kSpeedOfLight;  // 1/m
    const double radius_theory = 2 * std::sqrt(c.laser.a0) / kp;
    const double n0 = c.density / u.density;
    const double gamma_phase = 2 * kPi * kSpeedOfLight / c.laser.wavelength / plasma_frequency(c.density);
    const Layout& l = sim.fields().layout;
    // Until the pulse's peak is 6 plasma wavelengths into the plasma.
    const double until_y = c.plasma_start + c.plasma_ramp + 6 * 2 * kPi / kp;
    const int lo = c.absorber_layers.y, hi = c.cells.y - c.absorber_layers.y;
    double peak_y = 0;
    double u_max = 0;
    auto max_forward_momentum = [&] {
        Species* e = sim.find_species("electrons");
        std::vector<float> uy(size_t(e->count()));
        detail::copy(Backend::cpu, uy.data(), c.backend, e->component(4), uy.size() * sizeof(float));
        return uy.empty() ? 0.0 : double(*std::max_element(uy.begin(), uy.end()));
    };
    for (int n = 0; n < 4000; ++n) {
        sim.step();
        if (sim.step_index() % 50) continue;
        peak_y = (centroid(laser_on_axis(sim), lo, hi) + sim.window_offset().y) * c.cell[1];
        u_max = max_forward_momentum();
        std::printf("bubble run: step %llu, pulse at %.1f um, window offset %d, largest u_y of the electrons %.2f\n",
                    (unsigned long long)sim.step_index(), peak_y * 1e6, sim.window_offset().y, u_max);
        if (peak_y > until_y) break;
    }
    ASSERT_GT(peak_y, until_y) << "the pulse did not get far enough";
    // The cavity, slice by slice (constant y) behind the pulse: the azimuthal mean of the electron
    // density against the distance r from the axis. Where the electrons are blown out it falls below
    // n0/10 (past the trapped bunch on the axis, which fills the middle of the cavity) and climbs
    // back over n0/2 at the sheath: that r is the slice's blow-out radius. The bubble's radius is the
    // largest over the slices of the first bucket (1.5 λp behind the pulse), its length that of the
    // slices blown out to over half of it.
    std::vector<float> rho = owned_field(sim, "electrons_charge_density");
    auto density = [&](int i, int j, int k) { return -double(rho[size_t(i + int64_t(l.cells.x) * (j + int64_t(l.cells.y) * k))]) / n0; };
    const int ci = l.cells.x / 2, ck = l.cells.z / 2, reach = l.cells.x / 2;
    auto blow_out_radius = [&](int j) {
        std::vector<double> sum(size_t(reach), 0.0);
        std::vector<int> count(size_t(reach), 0);
        for (int k = 0; k < l.cells.z; ++k)
            for (int i = 0; i < l.cells.x; ++i) {
                const int r = int(std::hypot(i + 0.5 - ci, k + 0.5 - ck));
                if (r >= reach) continue;
                sum[size_t(r)] += density(i, j, k);
                ++count[size_t(r)];
            }
        int r = 0;
        while (r < reach / 2 && !(count[size_t(r)] && sum[size_t(r)] / count[size_t(r)] < 0.1)) ++r;
        if (r >= reach / 2) return 0.0;  // no cavity in this slice
        for (; r < reach; ++r)
            if (count[size_t(r)] && sum[size_t(r)] / count[size_t(r)] >= 0.5) return (r + 0.5) * c.cell[0];
        return 0.0;
    };
    const int pulse_j = int(centroid(laser_on_axis(sim), lo, hi));
    std::vector<double> radii(size_t(l.cells.y), 0.0);
    int widest = -1;
    const int first_bucket = std::max(lo + 1, pulse_j - int(1.5 * 2 * kPi / kp / c.cell[1]));
    for (int j = first_bucket; j <= pulse_j; ++j) {
        radii[size_t(j)] = blow_out_radius(j);
        if (widest < 0 || radii[size_t(j)] > radii[size_t(widest)]) widest = j;
    }
    ASSERT_GT(widest, 0);
    const double radius = radii[size_t(widest)];
    ASSERT_GT(radius, 0) << "no cavity behind the pulse";
    int front = widest, back = widest;
    while (front < pulse_j && radii[size_t(front + 1)] >= radius / 2) ++front;
    while (back > first_bucket && radii[size_t(back - 1)] >= radius / 2) --back;
    ASSERT_GT(back, lo + 1) << "the cavity reaches the window's back";
    const double length = (front - back + 1) * c.cell[1];
    std::printf("bubble (a0 %.1f, n %.3g m^-3, kp w0 %.2f): largest blow-out radius %.2f um (Lu et al. 2 sqrt(a0)/kp = %.2f um), "
                "%.2f um behind the pulse's centroid, cavity length %.2f um (lambda_p %.2f um); largest u_y %.2f (gamma_phi of the wake %.2f)\n",
                c.laser.a0, c.density, kp * c.laser.waist, radius * 1e6, radius_theory * 1e6, (pulse_j - widest) * c.cell[1] * 1e6,
                length * 1e6, 2 * kPi / kp * 1e6,
                u_max, gamma_phase);
    EXPECT_NEAR(radius / radius_theory, 1.0, 0.25);
    // Electrons faster than the wake (u_y above γφ) are trapped and ride it: docs/SIMULATION.md
    // records what this run reaches against Lu et al.'s energy gain over its distance.
}

}  // namespace
}  // namespace iris::sim
