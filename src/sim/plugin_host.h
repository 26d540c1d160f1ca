// The host side of the plugin contract (plugin.h): iris-sim's main. It parses the simulation's
// flags and every registered plugin option, loads the plugins with a data connector over the
// simulation, and runs the loop: hold() once before the first step, then per step advance,
// diagnostics, notify() when due, and hold() until no plugin holds.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/plugin.h"

namespace iris::sim {

class Simulation;

using PluginFactory = std::function<std::unique_ptr<Plugin>()>;

// The data connector over one rank's simulation: views in place, derived fields on demand.
class SimulationData : public DataConnector {
public:
    explicit SimulationData(Simulation& sim) : sim_(sim) {}
    SimulationInfo info() const override;
    uint64_t step() const override;
    double time() const override;
    std::vector<std::string> field_names() const override;
    FieldRef field(const std::string& name) override;
    std::vector<std::string> species_names() const override;
    ParticleRef particles(const std::string& species) override;

private:
    Simulation& sim_;
};

// The whole run over `comm` (MPI initialised by the caller): parse `args` (without the program
// name) with the plugins' options, build the simulation, load the plugins, step, unload. Returns
// 0 (also for --help); throws iris::Error with one line for bad input. `configured` is set once
// the command line was accepted (errors after that may be one rank's alone).
int run_simulation(const std::vector<std::string>& args, const std::vector<PluginFactory>& plugins, MPI_Comm comm,
                   bool* configured = nullptr);

// iris-sim: initialises MPI, runs the simulation with the plugins the factories make, returns
// the exit code (0, or 2 with one line on stderr for bad input or a failure).
int run_iris_sim(int argc, char** argv, const std::vector<PluginFactory>& plugins);

}  // namespace iris::sim
