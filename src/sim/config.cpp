#include "sim/config.h"

#include <cerrno>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>

#include "core/error.h"
#include "sim/units.h"

namespace iris::sim {

void apply_scenario_defaults(const std::string& scenario, SimConfig& c) {
    c.scenario = scenario;
    // c/ω_p at the default 1e25 m⁻³ is 1.68 µm; plasma scenarios resolve it with about 10 cells.
    const double skin = kSpeedOfLight / plasma_frequency(1e25);
    if (scenario == "thermal") {
        // A 1 keV plasma (Debye length 74 nm) at 50 nm cells: TSC keeps grid heating far below 1 %.
        c.cells = {32, 32, 32};
        c.cell[0] = c.cell[1] = c.cell[2] = 5e-8;
        c.temperature = 1.0;
        c.ppc = 8;
        c.mobile_ions = true;
        c.steps = 1000;
    } else if (scenario == "langmuir") {
        // One cold plasma wave along x seeded by a velocity perturbation.
        c.cells = {64, 4, 4};
        c.cell[0] = c.cell[1] = c.cell[2] = 0.05 * skin;
        c.temperature = 0;
        c.ppc = 16;
        c.amplitude = 0.01;
        c.mode = 1;
        c.steps = 1000;
    } else if (scenario == "weibel") {
        // Two cold counter-streaming electron beams along y over immobile ions: filaments in x-z.
        c.cells = {64, 4, 64};
        c.cell[0] = c.cell[1] = c.cell[2] = 0.1 * skin;
        c.temperature = 0;
        c.drift = 0.5;
        c.ppc = 8;
        c.steps = 1000;
    } else if (scenario == "khi") {
        // Two shear layers: plasma in the middle half (in x) streams along +y, the rest along -y;
        // ions stream with their electrons so that every layer is neutral and carries no current.
        // β0 = 0.5 keeps the surface mode (decay length β0 c / 0.6 ω_p) 8 cells wide.
        c.cells = {64, 128, 4};
        c.cell[0] = c.cell[1] = c.cell[2] = 0.1 * skin;
        // A little temperature: with cold pairs sharing positions and velocities, the fields
        // stay at round-off (1e-20 J) and the instability has no seed.
        c.temperature = 0.1;
        c.drift = 0.5;
        c.ppc = 25;
        c.mobile_ions = true;
        c.steps = 2000;
    } else if (scenario == "lwfa") {
        // A laser wakefield in the bubble regime that a laptop's two cores show within half a minute
        // (docs/SIMULATION.md derives it): 1e20 cm⁻³ (λp = 3.3 µm, ω/ωp = 4.2), a0 = 2 at 0.8 µm,
        // matched waist kp w0 = 2√a0 (1.5 µm), 2.5 fs σ of the intensity (cτ about λp/2), focused
        // where the plasma's up-ramp ends. Cells λ/16 along the pulse, 0.25 µm across; a cold plasma
        // on a lattice (no density noise), immobile ions, open boundaries, the laser from y-min.
        c.cells = {32, 256, 32};
        c.cell[0] = 0.25e-6;
        c.cell[1] = 0.05e-6;
        c.cell[2] = 0.25e-6;
        c.density = 1e26;
        c.temperature = 0;
        c.ppc = 2;
        c.placement = Placement::lattice;
        c.laser = LaserConfig{};
        c.laser.enabled = true;
        c.laser.a0 = 2.0;
        c.laser.duration = 2.5e-15;
        c.laser.waist = 1.5e-6;
        c.plasma_start = 1e-6;
        c.plasma_ramp = 1e-6;
        c.laser.focus = c.plasma_start + c.plasma_ramp;
        c.periodic[0] = c.periodic[1] = c.periodic[2] = false;
        c.steps = 2000;
    } else {
        throw Error("--scenario: unknown scenario '" + scenario + "' (expected lwfa, weibel, khi, langmuir or thermal)");
    }
}

namespace {

double parse_number(const std::string& flag, const std::string& text) {
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end || errno == ERANGE || !std::isfinite(v))
        throw Error(flag + ": '" + text + "' is not a number");
    return v;
}

long long parse_integer(const std::string& flag, const std::string& text) {
    char* end = nullptr;
    errno = 0;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end || errno == ERANGE) throw Error(flag + ": '" + text + "' is not an integer");
    return v;
}

bool parse_bool(const std::string& flag, const std::string& text) {
    if (text == "1" || text == "on" || text == "true" || text == "yes") return true;
    if (text == "0" || text == "off" || text == "false" || text == "no") return false;
    throw Error(flag + ": '" + text + "' is not 0/1 (or on/off)");
}

double positive(const std::string& flag, double v) {
    if (!(v > 0)) throw Error(flag + ": must be positive");
    return v;
}

}  // namespace

SimConfig parse_command_line(const std::vector<std::string>& args, OptionRegistry& plugin_options) {
    SimConfig c;
    // The scenario first: its defaults are the base the other flags change.
    std::string scenario = "thermal";
    for (size_t i = 0; i + 1 < args.size(); ++i)
        if (args[i] == "--scenario") scenario = args[i + 1];
    apply_scenario_defaults(scenario, c);
    bool dt_given = false, cfl_given = false;

    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& flag = args[i];
        auto value = [&]() -> const std::string& {
            if (i + 1 >= args.size()) throw Error(flag + ": needs a value");
            return args[++i];
        };
        auto number = [&]() { return parse_number(flag, value()); };
        auto integer = [&]() { return parse_integer(flag, value()); };
        auto triple_int = [&](Int3& out, int min) {
            for (int a = 0; a < 3; ++a) {
                long long v = integer();
                if (v < min || v > (1 << 24)) throw Error(flag + ": values must be integers of at least " + std::to_string(min));
                out[a] = int(v);
            }
        };
        if (flag == "--help" || flag == "-h") c.help = true;
        else if (flag == "--scenario") value();
        else if (flag == "-d") triple_int(c.decomposition, 1);
        else if (flag == "-g") triple_int(c.cells, 1);
        else if (flag == "-s") {
            c.steps = integer();
            if (c.steps < 0) throw Error("-s: the number of steps must not be negative");
        } else if (flag == "-m") c.moving_window = true;
        else if (flag == "--move-point") {
            c.move_point = number();
            if (!(c.move_point > 0)) throw Error("--move-point: must be positive");
        }
        else if (flag == "--periodic") {
            for (int a = 0; a < 3; ++a) c.periodic[a] = parse_bool(flag, value());
        } else if (flag == "--cell") {
            for (int a = 0; a < 3; ++a) c.cell[a] = positive(flag, number());
        } else if (flag == "--cfl") {
            c.cfl = number();
            cfl_given = true;
            if (!(c.cfl > 0)) throw Error("--cfl: must be positive");
        } else if (flag == "--dt") {
            c.dt = positive(flag, number());
            dt_given = true;
        } else if (flag == "--density") c.density = positive(flag, number());
        else if (flag == "--ppc") {
            c.ppc = integer();
            if (c.ppc < 0 || c.ppc > 100000) throw Error("--ppc: must be between 0 and 100000");
        } else if (flag == "--temperature") {
            c.temperature = number();
            if (c.temperature < 0) throw Error("--temperature: must not be negative");
        } else if (flag == "--drift") {
            c.drift = number();
            if (!(std::fabs(c.drift) < 1)) throw Error("--drift: |β| must be below 1");
        } else if (flag == "--amplitude") c.amplitude = number();
        else if (flag == "--mode") c.mode = integer();
        else if (flag == "--mobile-ions") c.mobile_ions = parse_bool(flag, value());
        else if (flag == "--ion-mass") c.ion_mass = positive(flag, number());
        else if (flag == "--shape") {
            std::string s = value();
            if (s == "cic") c.shape = 1;
            else if (s == "tsc") c.shape = 2;
            else throw Error("--shape: '" + s + "' (expected cic or tsc)");
        } else if (flag == "--pusher") {
            std::string s = value();
            if (s == "boris") c.pusher = Pusher::boris;
            else if (s == "vay") c.pusher = Pusher::vay;
            else if (s == "hc" || s == "higuera-cary") c.pusher = Pusher::higuera_cary;
            else throw Error("--pusher: '" + s + "' (expected boris, vay or hc)");
        } else if (flag == "--smoothing") {
            c.smoothing = integer();
            if (c.smoothing < 0 || c.smoothing > 8) throw Error("--smoothing: passes must be 0..8");
        } else if (flag == "--seed") c.seed = integer();
        else if (flag == "--absorber.cells") {
            c.absorber_cells = integer();
            if (c.absorber_cells < 0) throw Error("--absorber.cells: must not be negative");
        } else if (flag == "--absorber") {
            std::string s = value();
            if (s == "pml") c.absorber = AbsorberKind::pml;
            else if (s == "damping") c.absorber = AbsorberKind::damping;
            else throw Error("--absorber: '" + s + "' (expected pml or damping)");
        } else if (flag == "--absorber.strength") {
            c.absorber_strength = number();
            if (!(c.absorber_strength >= 0)) throw Error("--absorber.strength: must not be negative");
        } else if (flag == "--placement") {
            std::string s = value();
            if (s == "random") c.placement = Placement::random;
            else if (s == "lattice" || s == "quiet") c.placement = Placement::lattice;
            else throw Error("--placement: '" + s + "' (expected random or lattice)");
        }
        else if (flag == "--plasma.start") c.plasma_start = number();
        else if (flag == "--plasma.ramp") c.plasma_ramp = number();
        else if (flag == "--laser") c.laser.enabled = parse_bool(flag, value());
        else if (flag == "--a0") c.laser.a0 = number();
        else if (flag == "--wavelength") c.laser.wavelength = positive(flag, number());
        else if (flag == "--duration") c.laser.duration = positive(flag, number());
        else if (flag == "--waist") c.laser.waist = positive(flag, number());
        else if (flag == "--focus") c.laser.focus = number();
        else if (flag == "--laser.plane") c.laser.plane = int(integer());
        else if (flag == "--polarization") {
            std::string s = value();
            if (s == "x" || s == "linear") c.laser.polarization = Polarization::linear_x;
            else if (s == "z") c.laser.polarization = Polarization::linear_z;
            else if (s == "circular") c.laser.polarization = Polarization::circular;
            else throw Error("--polarization: '" + s + "' (expected x, z or circular)");
        } else if (flag == "--backend") c.backend = parse_backend(value());
        else if (flag == "--diag") c.diag_file = value();
        else if (flag == "--diag.period") {
            c.diag_period = integer();
            if (c.diag_period < 1) throw Error("--diag.period: must be at least 1");
        } else if (flag == "--openPMD.file") c.openpmd_file = value();
        else if (flag == "--openPMD.period") {
            c.openpmd_period = integer();
            if (c.openpmd_period < 0) throw Error("--openPMD.period: must not be negative");
        } else if (flag == "--openPMD.particleStride") {
            c.openpmd_particle_stride = integer();
            if (c.openpmd_particle_stride < 0) throw Error("--openPMD.particleStride: must not be negative (0: no particles)");
        } else if (flag == "--progress") c.progress_seconds = number();
        else if (flag == "--step-times") c.step_times_file = value();
        else if (flag == "--quiet") c.quiet = true;
        else if (flag == "--output") c.output_dir = value();
        else {
            // A plugin's prefixed option.
            bool found = false;
            if (flag.size() > 2 && flag.compare(0, 2, "--") == 0) {
                std::string name = flag.substr(2);
                for (const auto& o : plugin_options.options()) {
                    if (o.name != name) continue;
                    found = true;
                    switch (o.kind) {
                    case OptionRegistry::Kind::integer: *static_cast<long long*>(o.target) = integer(); break;
                    case OptionRegistry::Kind::number: *static_cast<double*>(o.target) = number(); break;
                    case OptionRegistry::Kind::text: *static_cast<std::string*>(o.target) = value(); break;
                    case OptionRegistry::Kind::flag: *static_cast<bool*>(o.target) = true; break;
                    }
                    break;
                }
            }
            if (!found) throw Error("unknown option '" + flag + "' (see --help)");
        }
    }
    if (dt_given && cfl_given) throw Error("--dt and --cfl: give one of them, not both");
    if (!dt_given) c.dt = 0;
    return c;
}

double courant_limit(const double cell[3]) {
    double s = 0;
    for (int a = 0; a < 3; ++a) s += 1.0 / (cell[a] * cell[a]);
    return 1.0 / (kSpeedOfLight * std::sqrt(s));
}

namespace {

std::string axis_name(int a) { return std::string(1, "xyz"[a]); }

std::string microns(double metres) {
    std::ostringstream s;
    s.precision(3);
    s << metres * 1e6 << " um";
    return s.str();
}

// Every open axis gets its layers: the given --absorber.cells, or min(16, cells/8) but at least 4.
// Whatever the size, at least kMinInterior cells (and no fewer than one layer's) stay between them.
void check_absorbers(SimConfig& c) {
    constexpr int kMinInterior = 8;
    const bool given = c.absorber_cells >= 0;
    bool any_open = false;
    for (int a = 0; a < 3; ++a) {
        c.absorber_layers[a] = 0;
        if (c.periodic[a]) continue;
        any_open = true;
        const int n = given ? int(c.absorber_cells) : std::clamp(c.cells[a] / 8, 4, 16);
        const int interior = c.cells[a] - 2 * n, needed = std::max(kMinInterior, n);
        if (interior < needed)
            throw Error((given ? "--absorber.cells " + std::to_string(n) : std::string("-g")) + ": open axis " + axis_name(a) +
                        " has " + std::to_string(c.cells[a]) + " cells, and its absorbing layers (" + std::to_string(n) +
                        " cells at each end" + (given ? "" : ", sized to the grid") + ") leave " + std::to_string(std::max(0, interior)) +
                        " between them; at least " + std::to_string(needed) + " are needed: give more cells (-g), " +
                        (given ? "fewer --absorber.cells" : "--absorber.cells N") + " or a periodic axis (--periodic)");
        c.absorber_layers[a] = n;
    }
    if (any_open && !given && c.absorber_layers.x + c.absorber_layers.y + c.absorber_layers.z > 0)
        c.notes.push_back("absorber: " + std::to_string(c.absorber_layers.x) + " x " + std::to_string(c.absorber_layers.y) + " x " +
                          std::to_string(c.absorber_layers.z) +
                          " cells at the open ends of x, y, z (sized to the grid; --absorber.cells N sets them)");
}

// The source sheet lies past the y-min absorber and before the y-max one; with the moving window
// the pulse is in the box whole before the window starts moving (it then never carries the source
// along); a beam wider than the box between the absorbers is said at start.
void check_laser(SimConfig& c) {
    const int ny = c.cells.y, layers = c.absorber_layers.y;
    if (c.laser.plane < 0) c.laser.plane = layers + 1;
    if (c.laser.plane < layers || c.laser.plane >= ny - layers)
        throw Error("--laser.plane " + std::to_string(c.laser.plane) + ": the source must lie between the y absorbers (cells " +
                    std::to_string(layers) + " to " + std::to_string(ny - layers - 1) + " of " + std::to_string(ny) + ")");
    if (c.moving_window) {
        // By default the peak rides where the pulse's front (3 σ of the field ahead) stays clear of
        // the y-max absorber.
        const double length = ny * c.cell[1], sigma = std::sqrt(2.0) * c.laser.duration * kSpeedOfLight;
        const double front = c.absorber_layers.y * c.cell[1] + 3 * sigma;
        const bool automatic = c.move_point < 0;
        if (automatic) c.move_point = (length - front) / length;
        const double start = window_start_time(c), end = laser_end_time(c.laser);
        if (start < end) {
            const double behind = (end - laser_peak_time(c.laser)) * kSpeedOfLight + laser_plane_y(c);
            const double needed = automatic ? behind + front : behind / c.move_point;
            std::ostringstream s;
            s << "-m: the window would start moving " << (end - start) * 1e15 << " fs before the pulse (--duration "
              << c.laser.duration * 1e15 << " fs) is injected whole; its peak must be able to reach --move-point " << c.move_point
              << (automatic ? " (sized to the box)" : "") << " of the box while its tail is still behind the source: the box must be at least "
              << int(std::ceil(needed / c.cell[1])) << " cells long along y (it has " << ny
              << "), or the pulse shorter, or --move-point larger";
            throw Error(s.str());
        }
        if (automatic)
            c.notes.push_back("moving window: starts when the pulse's peak is " + microns(c.move_point * length) + " into the box, " +
                              std::to_string(int(std::lround(start * 1e15))) + " fs from the start (--move-point " +
                              std::to_string(c.move_point).substr(0, 5) + ")");
    }
    for (int a : {0, 2}) {
        if (c.periodic[a]) continue;
        const double half = 0.5 * (c.cells[a] - 2 * c.absorber_layers[a]) * c.cell[a];
        if (c.laser.waist > half)
            c.notes.push_back("laser: the waist (" + microns(c.laser.waist) + ") is wider than half the box between the absorbers along " +
                              axis_name(a) + " (" + microns(half) + "): the absorbers take part of the beam");
    }
}

}  // namespace

void finish_config(SimConfig& c, int mpi_size) {
    long long ranks = 1LL * c.decomposition.x * c.decomposition.y * c.decomposition.z;
    if (ranks != mpi_size)
        throw Error("-d " + std::to_string(c.decomposition.x) + " " + std::to_string(c.decomposition.y) + " " +
                    std::to_string(c.decomposition.z) + ": " + std::to_string(ranks) + " ranks, but MPI runs " +
                    std::to_string(mpi_size));
    const int guard = 3;
    for (int a = 0; a < 3; ++a) {
        int per_rank = c.cells[a] / c.decomposition[a];
        if (per_rank < guard)
            throw Error("-g/-d: axis " + std::string(1, "xyz"[a]) + " has " + std::to_string(per_rank) +
                        " cells per rank; at least " + std::to_string(guard) + " are needed");
    }
    if (c.moving_window && c.periodic[1]) throw Error("-m: the moving window needs a non-periodic y axis (--periodic X 0 Z)");
    double limit = courant_limit(c.cell);
    if (c.dt == 0) {
        if (c.cfl >= 1) throw Error("--cfl " + std::to_string(c.cfl) + ": must be below 1 (the Courant limit)");
        c.dt = c.cfl * limit;
    } else if (c.dt >= limit) {
        std::ostringstream s;
        s << "--dt " << c.dt << " s violates the Courant condition: c*dt must be below " << limit
          << " s for cells of " << c.cell[0] << " x " << c.cell[1] << " x " << c.cell[2] << " m";
        throw Error(s.str());
    }
    if (c.laser.enabled && c.periodic[1]) throw Error("--laser: the laser enters from y-min, which must not be periodic");
    if (c.shape != 1 && c.shape != 2) throw Error("--shape: expected cic or tsc");
    check_absorbers(c);
    if (c.laser.enabled) check_laser(c);
    if (c.move_point < 0) c.move_point = 0.9;  // without the laser: when light from y-min crossed 0.9 of the box
}

double laser_peak_time(const LaserConfig& l) { return 4.0 * std::sqrt(2.0) * l.duration; }
double laser_end_time(const LaserConfig& l) { return 2.0 * laser_peak_time(l); }
double laser_plane_y(const SimConfig& c) { return c.laser.plane * c.cell[1]; }

double window_start_time(const SimConfig& c) {
    const double length = c.move_point * c.cells.y * c.cell[1];
    if (!c.laser.enabled) return length / kSpeedOfLight;
    return laser_peak_time(c.laser) + (length - laser_plane_y(c)) / kSpeedOfLight;
}

std::string usage_text(const OptionRegistry& plugin_options) {
    std::ostringstream s;
    s << R"(usage: [mpirun -np P] iris-sim [options]
A 3D electromagnetic particle-in-cell simulation (Yee FDTD, Boris, Esirkepov), SI at the interface.
  --scenario NAME        lwfa | weibel | khi | langmuir | thermal (default thermal); its defaults
                         are the base the other flags change
  -d PX PY PZ            ranks per axis (product = MPI size)       -g NX NY NZ  global cells
  -s STEPS               steps to run                              -m           moving window (+y)
  --periodic X Y Z       1/0 per axis (open axes get an absorbing layer)
  --cell DX DY DZ        cell size (m)        --cfl F  fraction of the Courant limit   --dt S  step (s)
  --density N            electron density (m^-3)    --ppc N  particles per cell per species
  --temperature KEV      electron (and ion) temperature    --drift BETA  stream velocity (weibel, khi)
  --amplitude U --mode M langmuir: seeded momentum u/c and wavelengths in the box along x
  --mobile-ions 0|1      push the ions     --ion-mass M  in electron masses
  --shape cic|tsc        --pusher boris|vay|hc    --smoothing N  binomial passes over J
  --seed N               random seed (particles are the same for any decomposition)
  --placement random|lattice   particles in a cell at random or on a regular lattice (quiet start)
  --absorber pml|damping the open boundaries' absorber: a convolutional PML (default) or exponential
                         damping (--absorber.strength S); --absorber.cells N layers, default
                         min(16, cells/8), at least 4, per open axis (docs/SIMULATION.md)
  --laser 0|1 --a0 A --wavelength M --duration S --waist M --focus Y --polarization x|z|circular
  --laser.plane J        Gaussian pulse from a source sheet at lab-frame y cell J (default: past the
                         y-min absorber) along +y (lwfa turns it on)
  --move-point F         -m: the window starts when the pulse's peak reached F of the box (default: where
                         its front stays clear of the y-max absorber; 0.9 without the laser)
  --plasma.start M --plasma.ramp M   lwfa: vacuum then a linear ramp up to --density
  --backend cpu|cuda     --diag FILE.csv --diag.period N   energies and the Gauss-law residual
  --openPMD.period N --openPMD.file NAME    --progress SECONDS (stderr)   --quiet   --output DIR
  --openPMD.particleStride N   every N-th particle into the openPMD output, its weighting times N
                         (default 1: all; 0: none)
  --step-times FILE.csv  rank 0 writes step,sim_ms,plugins_ms,particles_ms,fields_ms for every step (scripts/bench-all.sh)
)";
    if (!plugin_options.options().empty()) {
        s << "plugin options:\n";
        for (const auto& o : plugin_options.options())
            s << "  --" << o.name << "  " << o.help << " (default " << o.default_text << ")\n";
    }
    return s.str();
}

}  // namespace iris::sim
