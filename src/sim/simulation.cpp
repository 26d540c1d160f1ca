#include "sim/simulation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "sim/launch.h"
#include "sim/atomic.h"
#include "sim/reduce.h"

namespace iris::sim {

namespace {

// Every stored cell of a 3-component array takes the value one cell above along y (zero at the top).
void shift_down_y(Backend backend, const Layout l, float* data, float* scratch) {
    const int64_t volume = l.volume(), sy = l.stride(1);
    launch(backend, "shift window", 3 * volume, [=] IRIS_CPU_GPU(int64_t t) {
        int64_t n = t % volume;
        int j = int((n / l.extent.x) % l.extent.y);
        scratch[t] = j + 1 < l.extent.y ? data[t + sy] : 0.0f;
    });
    detail::copy(backend, data, backend, scratch, size_t(3 * volume) * sizeof(float));
}

template <typename Body>
void derive_cells(Backend backend, const Layout l, float* out, Body body) {
    launch(backend, "derived quantity", l.owned_volume(), [=] IRIS_CPU_GPU(int64_t n) {
        int64_t s = l.owned_index(n);
        out[s] = body(s);
    });
}

}  // namespace

Simulation::Simulation(const SimConfig& config, MPI_Comm comm) : config_(config) {
    const SimConfig& c = config_;
    units_ = Units::for_cell(c.cell[0]);
    domain_ = std::make_unique<Domain>(comm, c.decomposition, c.cells, c.periodic, kGuard, c.backend);
    const Layout& l = domain_->layout();
    fields_ = std::make_unique<Fields>(c.backend, l);
    scratch_ = Buffer<float>(c.backend, size_t(3 * l.volume()));
    rho_ = Buffer<float>(c.backend, size_t(l.volume()));

    solver_.dt = float(c.dt / units_.time);
    for (int a = 0; a < 3; ++a) solver_.inv_d[a] = float(units_.length / c.cell[a]);
    push_.dt = solver_.dt;
    for (int a = 0; a < 3; ++a) push_.inv_d[a] = solver_.inv_d[a];
    push_.pusher = c.pusher;
    push_.shape = c.shape;
    double cell_volume = c.cell[0] * c.cell[1] * c.cell[2];
    charge_density_ = float(1.0 / (cell_volume * units_.density));
    push_.charge_density = charge_density_;

    absorber_.cells = c.absorber_layers;
    absorber_.global_cells = c.cells;
    for (int a = 0; a < 3; ++a) {
        absorber_.open_low[a] = !c.periodic[a] && domain_->at_boundary(a, 0);
        absorber_.open_high[a] = !c.periodic[a] && domain_->at_boundary(a, 1);
        const int n = c.absorber_layers[a];
        if (n > 0) absorber_.strength[a] = float(c.absorber_strength * std::pow(32.0 / n, 3) * kSpeedOfLight * c.dt / c.cell[a]);
    }
    if (c.absorber == AbsorberKind::pml) {
        pml_ = std::make_unique<Pml>(c.backend, l, c.cells, c.absorber_layers, absorber_.open_low, absorber_.open_high,
                                     solver_.inv_d, solver_.dt);
        if (!pml_->active()) pml_.reset();
        absorber_.cells = {0, 0, 0};  // no damping beside it
    }
    laser_ = make_laser(c, units_);
    window_start_ = window_start_time(c) / units_.time;

    if (c.ppc > 0) {
        const double theta = c.temperature / kElectronRestEnergyKeV;  // kT / m_e c²
        const double gamma0 = 1.0 / std::sqrt(1.0 - c.drift * c.drift);
        PlasmaLoad electrons;
        electrons.ppc = int(c.ppc);
        electrons.seed = uint64_t(c.seed);
        electrons.momentum_seed = uint64_t(c.seed) * 7919ull + 17;
        electrons.weight = float(c.density * cell_volume / double(c.ppc));
        electrons.thermal_u = float(std::sqrt(theta));
        electrons.global_cells = c.cells;
        electrons.placement = c.placement;
        electrons.lattice = lattice_for(int(c.ppc));
        if (c.scenario == "lwfa") {
            electrons.profile_start = float(c.plasma_start / c.cell[1]);
            electrons.profile_ramp = float(c.plasma_ramp / c.cell[1]);
        }
        PlasmaLoad ions = electrons;
        ions.momentum_seed = uint64_t(c.seed) * 104729ull + 31;
        ions.thermal_u = float(std::sqrt(theta / c.ion_mass));
        if (c.scenario == "weibel") {
            electrons.drift = Drift::counter_streaming_y;
            electrons.drift_u = float(gamma0 * c.drift);
        } else if (c.scenario == "khi") {
            electrons.drift = ions.drift = Drift::shear_y;
            electrons.drift_u = ions.drift_u = float(gamma0 * c.drift);
        } else if (c.scenario == "langmuir") {
            electrons.drift = Drift::wave_x;
            electrons.drift_u = float(c.amplitude);
            electrons.mode = int(c.mode);
        }
        species_.push_back(std::make_unique<Species>(c.backend, "electrons", -1.0, 1.0, true));
        species_.push_back(std::make_unique<Species>(c.backend, "ions", 1.0, c.ion_mass, c.mobile_ions));
        loads_ = {electrons, ions};
        load_plasma(Box3{{l.guard, l.guard, l.guard}, {l.guard + l.cells.x, l.guard + l.cells.y, l.guard + l.cells.z}});
    }
}

void Simulation::load_plasma(Box3 cells) {
    for (size_t s = 0; s < species_.size(); ++s) species_[s]->load(domain_->layout(), cells, window_offset_y_, loads_[s]);
}

Species* Simulation::find_species(const std::string& name) {
    for (auto& s : species_)
        if (s->name() == name) return s.get();
    return nullptr;
}

void Simulation::fill_j_guards() {
    if (j_guards_valid_) return;
    float* j = fields_->j.data();
    domain_->fill_guards(&j, 1);
    j_guards_valid_ = true;
}

void Simulation::step() {
    Fields& f = *fields_;
    Domain& d = *domain_;
    std::unique_ptr<Stopwatch> watch;
    if (timing_) {
        watch = std::make_unique<Stopwatch>(config_.backend);
        watch->start();
    }
    // Particles see E^n, B^n and deposit J^{n+½} from their move x^n -> x^{n+1}.
    f.j.zero();
    for (auto& s : species_) push_and_deposit(*s, f, push_);
    sum_current_copies(f);
    add_laser_current(f, laser_, float((step_ + 0.5) * solver_.dt), window_offset_y_);
    float* j = f.j.data();
    d.add_guards(&j, 1);
    j_guards_valid_ = false;
    for (long long pass = 0; pass < config_.smoothing; ++pass) {
        fill_j_guards();
        if (smooth_scratch_.size() == 0) smooth_scratch_ = Buffer<float>(config_.backend, size_t(3 * f.layout.volume()));
        smooth_current(f, smooth_scratch_);
        j_guards_valid_ = false;
    }
    for (auto& s : species_)
        if (s->pushed()) s->migrate(d);

    if (watch) {
        timings_.particles_ms += watch->stop_ms();
        watch->start();
    }
    // Leap-frog: B^{n+½}, E^{n+1}, B^{n+1}; guards after every update.
    float* e = f.e.data();
    float* b = f.b.data();
    float* eb[2] = {e, b};
    advance_b(f, solver_, 0.5f * solver_.dt);
    if (pml_) pml_->correct_b(f, 0.5f * solver_.dt);
    d.fill_guards(&b, 1);
    advance_e(f, solver_);
    if (pml_) pml_->correct_e(f, solver_.dt);
    d.fill_guards(&e, 1);
    advance_b(f, solver_, 0.5f * solver_.dt);
    if (pml_) pml_->correct_b(f, 0.5f * solver_.dt);
    apply_absorber(f, absorber_);
    d.fill_guards(eb, 2);
    if (watch) {
        timings_.fields_ms += watch->stop_ms();
        ++timings_.steps;
    }
    ++step_;

    if (config_.moving_window) {
        // From its start (config.h: window_start_time) the window moves at c, a cell at a time.
        double moved = (double(step_) * solver_.dt - window_start_) * solver_.inv_d[1];  // y cells light went since
        if (moved >= 0) {
            int due = int(std::floor(moved)) + 1;
            while (window_offset_y_ < due) shift_window();
        }
    }
}

void Simulation::shift_window() {
    Fields& f = *fields_;
    Domain& d = *domain_;
    const Layout l = f.layout;
    // Every stored cell takes the value one cell above (the top guard holds the neighbour's first
    // row, or zero past the window's front), then the guards are refilled.
    for (Buffer<float>* buffer : {&f.e, &f.b}) shift_down_y(f.backend(), l, buffer->data(), scratch_.data());
    if (pml_) pml_->shift_y();
    float* eb[2] = {f.e.data(), f.b.data()};
    d.fill_guards(eb, 2);
    ++window_offset_y_;
    for (auto& s : species_) {
        s->shift_y(1);
        s->migrate(d);  // drops what fell behind the window, hands the rest down
    }
    if (d.at_boundary(1, 1))
        load_plasma(Box3{{l.guard, l.guard + l.cells.y - 1, l.guard}, {l.guard + l.cells.x, l.guard + l.cells.y, l.guard + l.cells.z}});
}

Energies Simulation::energies() {
    Energies out;
    double f[2];
    field_energy(*fields_, f);
    std::vector<double> values = {f[0], f[1]};
    for (auto& s : species_) values.push_back(kinetic_energy(*s, reduce_scratch_));
    domain_->sum(values.data(), int(values.size()));
    const SimConfig& c = config_;
    double cell_volume = c.cell[0] * c.cell[1] * c.cell[2];
    out.e = values[0] * units_.energy_density * cell_volume;
    out.b = values[1] * units_.energy_density * cell_volume;
    const double rest = kElectronMass * kSpeedOfLight * kSpeedOfLight;
    for (size_t s = 0; s < species_.size(); ++s) out.kinetic.push_back(values[2 + s] * rest);
    return out;
}

const Buffer<float>& Simulation::charge_density() {
    rho_.zero();
    for (auto& s : species_) deposit_density(*s, fields_->layout, rho_.data(), 0, 0.0f, config_.shape, charge_density_, 0);
    float* r = rho_.data();
    domain_->add_guards(&r, 1, 1);
    return rho_;
}

FieldRef Simulation::node_charge_density() {
    charge_density();
    const Layout l = fields_->layout;
    float* r = rho_.data();
    // With --smoothing the field sees the filtered current S J; the filter commutes with the
    // discrete divergence, so div E follows S ρ: the same passes over ρ (its guards refreshed).
    for (long long pass = 0; pass < config_.smoothing; ++pass) {
        domain_->fill_guards(&r, 1, 1);
        smooth_binomial(config_.backend, l, r, 1, scratch_.data());
    }
    domain_->fill_guards(&r, 1, 1);
    FieldRef f = scalar_ref(rho_, units_.charge_density, "C/m^3");
    for (auto& s : f.stagger) s = {0.0f, 0.0f, 0.0f};
    return f;
}

double Simulation::gauss_residual() {
    node_charge_density();
    const Buffer<float>& rho = rho_;
    const Layout l = fields_->layout;
    VectorField e = fields_->view(fields_->e);
    const float* r = rho.data();
    const float ix = solver_.inv_d[0], iy = solver_.inv_d[1], iz = solver_.inv_d[2];
    const int64_t sy = l.stride(1), sz = l.stride(2);
    double local = reduce_max(config_.backend, l.owned_volume(), [=] IRIS_CPU_GPU(int64_t n) {
        int64_t s = l.owned_index(n);
        float div = (e.c[0][s] - e.c[0][s - 1]) * ix + (e.c[1][s] - e.c[1][s - sy]) * iy + (e.c[2][s] - e.c[2][s - sz]) * iz;
        return double(fabsf(div - r[s]));
    }, reduce_scratch_);
    double worst = domain_->max(local);
    // The scale: the charge density of the configured electron density, e·n / ε0 (internal).
    double scale = config_.density / units_.density;
    return worst / scale;
}

SimulationInfo Simulation::info() const {
    SimulationInfo i;
    i.global_cells = config_.cells;
    i.cell_size = {float(config_.cell[0]), float(config_.cell[1]), float(config_.cell[2])};
    i.decomposition = config_.decomposition;
    i.rank_coords = domain_->coords();
    const Layout& l = domain_->layout();
    i.local_lo = l.lo;
    i.local_hi = {l.lo.x + l.cells.x, l.lo.y + l.cells.y, l.lo.z + l.cells.z};
    i.window_offset = {0, window_offset_y_, 0};
    i.dt = config_.dt;
    i.backend = config_.backend;
    i.comm = domain_->comm();
    i.scenario = config_.scenario;
    i.output_dir = config_.output_dir;
    return i;
}

std::vector<std::string> Simulation::field_names() const {
    std::vector<std::string> names = {"E", "B", "J", "E_magnitude", "B_magnitude", "J_magnitude",
                                      "field_energy_density", "poynting_magnitude", "charge_density"};
    for (auto& s : species_) {
        names.push_back(s->name() + "_charge_density");
        names.push_back(s->name() + "_energy_density");
    }
    return names;
}

FieldRef Simulation::vector_ref(Buffer<float>& f, int kind) {
    const Layout& l = fields_->layout;
    FieldRef r;
    r.data = f.data();
    r.data_lo = {l.lo.x - l.guard, l.lo.y - l.guard, l.lo.z - l.guard};
    r.extent = l.extent;
    r.stride_x = 1;
    r.stride_y = l.stride(1);
    r.stride_z = l.stride(2);
    r.components = 3;
    r.component_stride = l.volume();
    r.guard = l.guard;
    if (kind == 1) {  // B
        r.stagger[0] = {0.0f, 0.5f, 0.5f};
        r.stagger[1] = {0.5f, 0.0f, 0.5f};
        r.stagger[2] = {0.5f, 0.5f, 0.0f};
        r.unit_si = units_.bfield;
        r.unit = "T";
    } else {  // E and J
        r.stagger[0] = {0.5f, 0.0f, 0.0f};
        r.stagger[1] = {0.0f, 0.5f, 0.0f};
        r.stagger[2] = {0.0f, 0.0f, 0.5f};
        r.unit_si = kind == 0 ? units_.efield : units_.current_density;
        r.unit = kind == 0 ? "V/m" : "A/m^2";
    }
    return r;
}

FieldRef Simulation::scalar_ref(Buffer<float>& memory, double unit_si, const char* unit) {
    FieldRef r = vector_ref(memory, 0);
    r.components = 1;
    r.component_stride = 0;
    for (auto& s : r.stagger) s = {0.5f, 0.5f, 0.5f};
    r.unit_si = unit_si;
    r.unit = unit;
    return r;
}

namespace {

// The three components of a staggered vector averaged to the centre of cell n (storage index).
IRIS_CPU_GPU IRIS_INLINE Vec3 centred(VectorField v, int64_t n, int64_t sx, int64_t sy, int64_t sz, bool is_b) {
    if (!is_b) {
        // E_x at (i+½, j, k): average over j, j+1 and k, k+1; likewise the others.
        return {0.25f * (v.c[0][n] + v.c[0][n + sy] + v.c[0][n + sz] + v.c[0][n + sy + sz]),
                0.25f * (v.c[1][n] + v.c[1][n + sx] + v.c[1][n + sz] + v.c[1][n + sx + sz]),
                0.25f * (v.c[2][n] + v.c[2][n + sx] + v.c[2][n + sy] + v.c[2][n + sx + sy])};
    }
    // B_x at (i, j+½, k+½): average over i, i+1.
    return {0.5f * (v.c[0][n] + v.c[0][n + sx]), 0.5f * (v.c[1][n] + v.c[1][n + sy]), 0.5f * (v.c[2][n] + v.c[2][n + sz])};
}

}  // namespace

FieldRef Simulation::field(const std::string& name) {
    Fields& f = *fields_;
    const Layout l = f.layout;
    if (name == "E") return vector_ref(f.e, 0);
    if (name == "B") return vector_ref(f.b, 1);
    if (name == "J") {
        fill_j_guards();
        return vector_ref(f.j, 2);
    }
    // Derived, cell-centred scalars into the name's own memory; owned cells computed, guards exchanged.
    const std::vector<std::string> known = field_names();
    if (std::find(known.begin(), known.end(), name) == known.end())
        throw Error("field '" + name + "': unknown (known: E, B, J, E_magnitude, ... charge_density, <species>_charge_density)");
    Buffer<float>& memory = derived_[name];
    if (memory.size() != size_t(l.volume()) || memory.backend() != f.backend()) memory = Buffer<float>(f.backend(), size_t(l.volume()));
    float* out = memory.data();
    const int64_t sx = 1, sy = l.stride(1), sz = l.stride(2);
    double unit = 1;
    const char* symbol = "";
    VectorField e = f.view(f.e), b = f.view(f.b), j = f.view(f.j);
    if (name == "E_magnitude") {
        derive_cells(f.backend(), l, out, [=] IRIS_CPU_GPU(int64_t s) { return length(centred(e, s, sx, sy, sz, false)); });
        unit = units_.efield, symbol = "V/m";
    } else if (name == "B_magnitude") {
        derive_cells(f.backend(), l, out, [=] IRIS_CPU_GPU(int64_t s) { return length(centred(b, s, sx, sy, sz, true)); });
        unit = units_.bfield, symbol = "T";
    } else if (name == "J_magnitude") {
        fill_j_guards();
        derive_cells(f.backend(), l, out, [=] IRIS_CPU_GPU(int64_t s) { return length(centred(j, s, sx, sy, sz, false)); });
        unit = units_.current_density, symbol = "A/m^2";
    } else if (name == "field_energy_density") {
        derive_cells(f.backend(), l, out, [=] IRIS_CPU_GPU(int64_t s) {
            Vec3 ev = centred(e, s, sx, sy, sz, false), bv = centred(b, s, sx, sy, sz, true);
            return 0.5f * (dot(ev, ev) + dot(bv, bv));
        });
        unit = units_.energy_density, symbol = "J/m^3";
    } else if (name == "poynting_magnitude") {
        derive_cells(f.backend(), l, out, [=] IRIS_CPU_GPU(int64_t s) { return length(cross(centred(e, s, sx, sy, sz, false), centred(b, s, sx, sy, sz, true))); });
        unit = units_.energy_density * kSpeedOfLight, symbol = "W/m^2";
    } else if (name == "charge_density") {
        // All species together: zero in a neutral plasma, the wake's exposed ions and compressed
        // electrons where it is not. Below 1e-5 of the configured density's charge e·n it is zero:
        // what the species leave there is float32 round-off (about 1e-7 of each), which an automatic
        // range would magnify into a picture of a neutral start.
        memory.zero();
        for (auto& sp : species_) deposit_density(*sp, l, out, 0, 0.5f, config_.shape, charge_density_, charge_density_);
        domain_->add_guards(&out, 1, 1);
        const float floor = float(1e-5 * config_.density / units_.density);
        launch(f.backend(), "charge round-off", l.volume(), [=] IRIS_CPU_GPU(int64_t n) {
            if (fabsf(out[n]) <= floor) out[n] = 0.0f;
        });
        unit = units_.charge_density, symbol = "C/m^3";
    } else {
        Species* species = nullptr;
        int what = -1;
        for (auto& sp : species_) {
            if (name == sp->name() + "_charge_density") species = sp.get(), what = 0;
            if (name == sp->name() + "_energy_density") species = sp.get(), what = 1;
        }
        memory.zero();
        deposit_density(*species, l, out, what, 0.5f, config_.shape, charge_density_, charge_density_);
        domain_->add_guards(&out, 1, 1);
        unit = what == 0 ? units_.charge_density : units_.energy_density;
        symbol = what == 0 ? "C/m^3" : "J/m^3";
    }
    domain_->fill_guards(&out, 1, 1);
    return scalar_ref(memory, unit, symbol);
}

ParticleRef Simulation::particles(const std::string& name) {
    Species* s = find_species(name);
    if (!s) throw Error("species '" + name + "': unknown");
    ParticleRef r;
    r.species = name;
    r.count = s->count();
    for (int c = 0; c < 3; ++c) {
        r.cell[c] = s->cells(c);
        r.offset[c] = s->component(c);
        r.momentum[c] = s->component(3 + c);
    }
    r.weighting = s->component(6);
    r.charge_si = s->charge() * kElementaryCharge;
    r.mass_si = s->mass() * kElectronMass;
    return r;
}

}  // namespace iris::sim
