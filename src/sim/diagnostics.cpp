#include "sim/diagnostics.h"

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace iris::sim {

EnergyLog::EnergyLog(const std::string& path, Simulation& sim, long long period) : period_(period) {
    if (sim.domain().rank() != 0) return;
    file_ = std::fopen(path.c_str(), "w");
    if (!file_) throw Error("--diag " + path + ": cannot create (" + std::strerror(errno) + ")");
    std::fprintf(file_, "step,time_s,energy_E_J,energy_B_J,energy_kinetic_J,energy_total_J");
    for (auto& s : sim.species()) std::fprintf(file_, ",energy_kinetic_%s_J", s->name().c_str());
    std::fprintf(file_, ",gauss_residual\n");
}

EnergyLog::~EnergyLog() {
    if (file_) std::fclose(file_);
}

void EnergyLog::write(Simulation& sim) {
    Energies e = sim.energies();
    double residual = sim.gauss_residual();
    if (!file_) return;
    std::fprintf(file_, "%llu,%.9e,%.9e,%.9e,%.9e,%.9e", (unsigned long long)sim.step_index(), sim.time(), e.e, e.b,
                 e.total_kinetic(), e.total());
    for (double k : e.kinetic) std::fprintf(file_, ",%.9e", k);
    std::fprintf(file_, ",%.3e\n", residual);
    std::fflush(file_);
}

Progress::Progress(double interval_seconds, long long total_steps, bool enabled)
    : interval_(interval_seconds), total_(total_steps), enabled_(enabled && interval_seconds > 0),
      start_(Clock::now()), last_(start_) {}

void Progress::update(uint64_t step) {
    if (!enabled_) return;
    auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < interval_) return;
    last_ = now;
    print(step);
}

void Progress::finish(uint64_t step) {
    if (enabled_) print(step);
}

void Progress::print(uint64_t step) {
    double seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    double rate = seconds > 0 ? double(step) / seconds : 0;
    double eta = rate > 0 ? double(total_ - (long long)step) / rate : 0;
    std::fprintf(stderr, "iris-sim: step %llu/%lld (%.1f%%), %.2f steps/s, ETA %.0f s\n", (unsigned long long)step, total_,
                 total_ ? 100.0 * double(step) / double(total_) : 100.0, rate, eta);
}

}  // namespace iris::sim
