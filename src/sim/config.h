// Everything a run is made of, in SI at the interface: the command line of iris-sim (SPEC §6),
// the scenario defaults it starts from, and the checks that turn a bad value into one clear line.
#pragma once

#include <string>
#include <vector>

#include "core/vec.h"
#include "exec/device.h"
#include "sim/plugin.h"
#include "sim/pusher.h"

namespace iris::sim {

enum class Polarization { linear_x, linear_z, circular };

struct LaserConfig {
    bool enabled = false;
    double a0 = 8.0;
    double wavelength = 0.8e-6;  // m
    double duration = 5e-15;     // s, σ of the intensity envelope (PIConGPU's PULSE_DURATION)
    double waist = 4.25e-6;      // m, 1/e radius of the field at focus
    double focus = 4.62e-6;      // m, focus position along y from the window's y-min
    Polarization polarization = Polarization::linear_x;
    int plane = -1;              // cell layer along y where it is injected (-1: just inside the absorber)
};

struct SimConfig {
    std::string scenario = "thermal";
    Int3 decomposition{1, 1, 1};
    Int3 cells{32, 32, 32};
    long long steps = 100;
    bool moving_window = false;
    double move_point = 0.9;  // the window starts moving when light from y-min has crossed this fraction
    bool periodic[3] = {true, true, true};
    double cell[3] = {5e-8, 5e-8, 5e-8};  // m
    double cfl = 0.99;       // fraction of the Courant limit (used when dt is 0)
    double dt = 0;           // s
    double density = 1e25;   // m⁻³, electrons
    long long ppc = 8;
    double temperature = 1.0;  // keV, electrons (ions take the same)
    double drift = 0.0;        // β of the streams (weibel, khi)
    double amplitude = 0.01;   // langmuir: velocity perturbation u/c of the seeded mode
    long long mode = 1;        // langmuir: wavelengths in the box along x
    bool mobile_ions = false;
    double ion_mass = 1836.15267343;  // in electron masses
    int shape = 2;             // 1 CIC, 2 TSC
    Pusher pusher = Pusher::boris;
    long long smoothing = 0;   // binomial passes over J per step
    long long seed = 1;
    long long absorber_cells = 32;
    double absorber_strength = 1.0e-3;  // damping per step exp(-strength·d²), d in cells into the layer
    double plasma_start = 4e-6;  // lwfa: vacuum before the plasma (m, from y-min) ...
    double plasma_ramp = 4e-6;   // ... and the linear up-ramp
    LaserConfig laser;
    Backend backend = Backend::cpu;
    std::string diag_file;
    long long diag_period = 10;
    std::string openpmd_file;
    long long openpmd_period = 0;
    double progress_seconds = 5.0;
    std::string step_times_file;  // rank 0 writes step,sim_ms,plugins_ms per step (benchmarks)
    bool quiet = false;
    std::string output_dir = ".";
    bool help = false;
};

// Fills `config` with the defaults of its scenario (lwfa, weibel, khi, langmuir, thermal).
void apply_scenario_defaults(const std::string& scenario, SimConfig& config);

// Parses iris-sim's command line and every registered plugin option; throws iris::Error with
// one line naming the flag on a bad or unknown option. `--scenario` is read first so that the
// other flags override its defaults, whatever their order.
SimConfig parse_command_line(const std::vector<std::string>& args, OptionRegistry& plugin_options);

// The checks that need the whole configuration: decomposition vs. MPI size, cell counts,
// Courant limit (or computes dt from --cfl). Throws iris::Error.
void finish_config(SimConfig& config, int mpi_size);

// The Courant limit of the Yee scheme: c dt < 1 / sqrt(Σ 1/dx_a²).
double courant_limit(const double cell[3]);

std::string usage_text(const OptionRegistry& plugin_options);

}  // namespace iris::sim
