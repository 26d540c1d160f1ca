#include "sim/plugin_host.h"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "core/error.h"
#include "exec/rank_device.h"
#include "sim/config.h"
#include "sim/diagnostics.h"
#include "sim/output.h"
#include "sim/simulation.h"

namespace iris::sim {

SimulationInfo SimulationData::info() const { return sim_.info(); }
uint64_t SimulationData::step() const { return sim_.step_index(); }
double SimulationData::time() const { return sim_.time(); }
std::vector<std::string> SimulationData::field_names() const { return sim_.field_names(); }
FieldRef SimulationData::field(const std::string& name) {
    synchronize(sim_.config().backend);
    FieldRef r = sim_.field(name);
    synchronize(sim_.config().backend);
    return r;
}
std::vector<std::string> SimulationData::species_names() const {
    std::vector<std::string> names;
    for (auto& s : sim_.species()) names.push_back(s->name());
    return names;
}
ParticleRef SimulationData::particles(const std::string& species) {
    synchronize(sim_.config().backend);
    return sim_.particles(species);
}

namespace {

// SIGINT or SIGTERM (Ctrl-C on mpirun, which forwards it) asks for a clean stop: the ranks agree on
// it once per step (and per hold cycle), so that every rank leaves the loop at the same step and the
// plugins are unloaded (the server is told the simulation finished).
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int signal) { g_signal = signal; }

bool stop_requested(MPI_Comm comm) {
    int stop = g_signal != 0;
    MPI_Allreduce(MPI_IN_PLACE, &stop, 1, MPI_INT, MPI_MAX, comm);
    return stop != 0;
}

// Returns false when a stop was requested while holding.
// The output folder is made at start (with its parents) and probed for writing, so that a path
// that cannot be used is one line before the first step, not a lost run at the first write.
void prepare_output_dir(const std::string& dir, MPI_Comm comm) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    std::string problem;
    if (rank == 0) {
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) {
            problem = "cannot create the folder '" + dir + "': " + ec.message();
        } else {
            const std::string probe = dir + "/.iris-write-test-" + std::to_string(::getpid());
            std::FILE* f = std::fopen(probe.c_str(), "w");
            if (!f) problem = "cannot write into the folder '" + dir + "': " + std::strerror(errno);
            else {
                std::fclose(f);
                std::remove(probe.c_str());
            }
        }
    }
    int length = int(problem.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, comm);
    problem.resize(size_t(length));
    if (length) MPI_Bcast(problem.data(), length, MPI_CHAR, 0, comm);
    if (!problem.empty()) throw Error("--output: " + problem);
}

bool hold_while_asked(std::vector<Plugin*>& loaded, uint64_t step, MPI_Comm comm) {
    bool holding = true;
    while (holding) {
        holding = false;
        for (Plugin* p : loaded) holding = p->hold(step) || holding;
        if (holding && stop_requested(comm)) return false;
    }
    return true;
}

}  // namespace

int run_simulation(const std::vector<std::string>& args, const std::vector<PluginFactory>& factories, MPI_Comm comm,
                   bool* configured) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    std::vector<std::unique_ptr<Plugin>> plugins;
    OptionRegistry options;
    for (const auto& make : factories) {
        plugins.push_back(make());
        plugins.back()->register_options(options);
    }
    SimConfig config = parse_command_line(args, options);
    if (config.help) {
        if (rank == 0) std::fputs(usage_text(options).c_str(), stdout);
        return 0;
    }
    finish_config(config, size);
    if (rank == 0 && !config.quiet)
        for (const std::string& note : config.notes) std::fprintf(stderr, "iris-sim: %s\n", note.c_str());
    prepare_output_dir(config.output_dir, comm);
    // Collective: every rank parsed the same command line.
    if (config.backend == Backend::cuda) use_device_of_local_rank(comm);
    if (config.openpmd_period > 0 && !openpmd_available())
        throw Error("--openPMD.period: this build has no openPMD writer (src/io/openpmd)");
    // Benchmarks read the simulation's and the plugins' share of every step from this file (rank 0's);
    // all ranks learn whether it opened, so that a bad path is one line before anything runs.
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> step_times(nullptr, std::fclose);
    if (!config.step_times_file.empty()) {
        int opened = 1;
        if (rank == 0) {
            step_times.reset(std::fopen(config.step_times_file.c_str(), "w"));
            opened = step_times != nullptr;
        }
        MPI_Bcast(&opened, 1, MPI_INT, 0, comm);
        if (!opened) throw Error("--step-times: cannot write '" + config.step_times_file + "'");
        if (step_times) std::fputs("step,sim_ms,plugins_ms,particles_ms,fields_ms\n", step_times.get());
    }
    if (configured) *configured = true;

    Simulation sim(config, comm);
    // The step's two phases on the device's clock (particles: push, deposit, migration; fields: the
    // leap-frog with its guard exchanges), so that a step slowed by a plugin shows which phase slowed.
    if (!config.step_times_file.empty()) sim.set_timing(true);
    SimulationData data(sim);
    std::unique_ptr<EnergyLog> log;
    if (!config.diag_file.empty()) log = std::make_unique<EnergyLog>(config.diag_file, sim, config.diag_period);
    Progress progress(config.progress_seconds, config.steps, rank == 0 && !config.quiet);

    using Clock = std::chrono::steady_clock;
    auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    std::vector<Plugin*> loaded;
    for (auto& p : plugins)
        if (p->load(data)) loaded.push_back(p.get());
    try {
        if (log) log->write(sim);
        std::signal(SIGINT, on_stop_signal);
        std::signal(SIGTERM, on_stop_signal);
        bool running = hold_while_asked(loaded, sim.step_index(), sim.domain().comm());
        const std::string openpmd_pattern = openpmd_file_pattern(config.output_dir, config.openpmd_file.empty() ? "simData" : config.openpmd_file);
        for (long long n = 0; running && n < config.steps; ++n) {
            auto t0 = Clock::now();
            const StepTimings before = sim.timings();
            sim.step();
            if (step_times) synchronize(config.backend);  // the step's kernels, not only their launches
            auto t1 = Clock::now();
            uint64_t step = sim.step_index();
            if (log && log->due(step)) log->write(sim);
            if (config.openpmd_period > 0 && step % uint64_t(config.openpmd_period) == 0) {
                // A failed write (a full disk, a removed folder) loses that step's file, not the run:
                // every rank throws alike (collective), rank 0 says so and the steps go on.
                try {
                    write_mesh_brick(sim.domain().comm(), openpmd_pattern, collect_mesh_brick(sim, config.openpmd_particle_stride));
                } catch (const Error& e) {
                    if (rank == 0) std::fprintf(stderr, "iris-sim: step %llu: no openPMD output: %s\n", (unsigned long long)step, e.what());
                }
            }
            auto t2 = Clock::now();
            for (Plugin* p : loaded) {
                uint64_t period = p->period(), start = p->start();
                if (period > 0 && step >= start && (step - start) % period == 0) p->notify(step);
            }
            running = hold_while_asked(loaded, step, sim.domain().comm()) && !stop_requested(sim.domain().comm());
            if (step_times) {
                const StepTimings& after = sim.timings();
                std::fprintf(step_times.get(), "%llu,%.4f,%.4f,%.4f,%.4f\n", (unsigned long long)step, ms(t0, t1), ms(t2, Clock::now()),
                             after.particles_ms - before.particles_ms, after.fields_ms - before.fields_ms);
                std::fflush(step_times.get());
            }
            progress.update(step);
            if (!running && rank == 0) std::fprintf(stderr, "iris-sim: stopped by a signal after step %llu\n", (unsigned long long)step);
        }
        progress.finish(sim.step_index());
    } catch (...) {
        for (Plugin* p : loaded) p->unload();
        throw;
    }
    for (Plugin* p : loaded) p->unload();
    return 0;
}

int run_iris_sim(int argc, char** argv, const std::vector<PluginFactory>& plugins) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    int code = 0;
    bool configured = false;
    try {
        code = run_simulation(std::vector<std::string>(argv + 1, argv + argc), plugins, MPI_COMM_WORLD, &configured);
    } catch (const std::exception& e) {
        // Command-line errors happen on every rank alike: rank 0 says it once. A failure while
        // running may be one rank's alone: it says so and takes the others down.
        if (!configured) {
            if (rank == 0) std::fprintf(stderr, "iris-sim: %s\n", e.what());
            code = 2;
        } else {
            std::fprintf(stderr, "iris-sim: rank %d: %s\n", rank, e.what());
            std::fflush(stderr);
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
    }
    MPI_Finalize();
    return code;
}

}  // namespace iris::sim
