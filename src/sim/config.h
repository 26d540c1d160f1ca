// Everything a run is made of, in SI at the interface: the command line of iris-sim
// (docs/SIMULATION.md, "Command line and output"), the scenario defaults it starts from, and the
// checks that turn a bad value into one clear line.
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
    double focus = 4.62e-6;      // m, focus position along y in the lab frame (from the first window's y-min)
    Polarization polarization = Polarization::linear_x;
    // The source sheet's cell layer along y, in the lab frame (the physical grid: it stays where it
    // is when the window moves). -1: the first layer past the y-min absorber.
    int plane = -1;
};

// Where a species' macro-particles start inside their cell: at random (a thermal plasma's noise)
// or on a regular lattice of ppc = px·py·pz points (a "quiet start", PIConGPU's Quiet and WarpX's
// NUniformPerCell): a cold plasma then starts without any density noise.
enum class Placement { random, lattice };

// What absorbs the fields at the open boundaries: a convolutional perfectly matched layer (pml.h,
// the default) or PIConGPU's exponential damping (fields.h).
enum class AbsorberKind { pml, damping };

struct SimConfig {
    std::string scenario = "thermal";
    Int3 decomposition{1, 1, 1};
    Int3 cells{32, 32, 32};
    long long steps = 100;
    bool moving_window = false;
    // -m: the window starts moving when the pulse's peak (light from y-min without the laser) has
    // crossed this fraction of the box (window_start_time). -1: finish_config picks it (with the
    // laser, where the pulse's front stays clear of the y-max absorber; else 0.9).
    double move_point = -1;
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
    Placement placement = Placement::random;
    AbsorberKind absorber = AbsorberKind::pml;
    // Field absorber's layers on every open boundary. -1: sized to the grid,
    // min(16, cells/8) but at least 4 per open axis; finish_config resolves it into absorber_layers.
    long long absorber_cells = -1;
    double absorber_strength = 1.0e-3;  // S of the damping: see Absorber (fields.h)
    Int3 absorber_layers{0, 0, 0};      // resolved per axis by finish_config (0 on periodic axes)
    double plasma_start = 4e-6;  // lwfa: vacuum before the plasma (m, from y-min) ...
    double plasma_ramp = 4e-6;   // ... and the linear up-ramp
    LaserConfig laser;
    Backend backend = Backend::cpu;
    std::string diag_file;
    long long diag_period = 10;
    std::string openpmd_file;
    long long openpmd_period = 0;
    long long openpmd_particle_stride = 1;  // every N-th particle into the openPMD output (0: none)
    double progress_seconds = 5.0;
    std::string step_times_file;  // rank 0 writes step,sim_ms,plugins_ms per step (benchmarks)
    bool quiet = false;
    std::string output_dir = ".";
    bool help = false;
    // What finish_config chose for the user (sizes scaled to the grid, a beam wider than the box):
    // one line each, printed at start by rank 0.
    std::vector<std::string> notes;
};

// Fills `config` with the defaults of its scenario (lwfa, weibel, khi, langmuir, thermal).
void apply_scenario_defaults(const std::string& scenario, SimConfig& config);

// Parses iris-sim's command line and every registered plugin option; throws iris::Error with
// one line naming the flag on a bad or unknown option. `--scenario` is read first so that the
// other flags override its defaults, whatever their order.
SimConfig parse_command_line(const std::vector<std::string>& args, OptionRegistry& plugin_options);

// The checks that need the whole configuration: decomposition vs. MPI size, cell counts,
// Courant limit (or computes dt from --cfl), absorbers that leave an interior, a laser source
// outside the absorbers, a moving window that starts only once the pulse is in the box. Resolves
// the automatic sizes (absorber_layers) and says so in `notes`. Throws iris::Error.
void finish_config(SimConfig& config, int mpi_size);

// The laser pulse's timing at its source sheet (SI): the envelope peaks at laser_peak_time and the
// sheet is silent after laser_end_time (it starts and ends at 3.4e-4 of the peak field).
double laser_peak_time(const LaserConfig& laser);
double laser_end_time(const LaserConfig& laser);
// The source sheet's position along y in the lab frame (m), once finish_config placed it.
double laser_plane_y(const SimConfig& config);
// When the moving window starts (s): with the laser, when the pulse's peak has travelled from the
// sheet to --move-point of the box (so the peak then rides at that place); without it, when light
// from y-min has crossed that fraction of the box.
double window_start_time(const SimConfig& config);

// The Courant limit of the Yee scheme: c dt < 1 / sqrt(Σ 1/dx_a²).
double courant_limit(const double cell[3]);

std::string usage_text(const OptionRegistry& plugin_options);

}  // namespace iris::sim
