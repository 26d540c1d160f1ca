// Simulations by name: the connected ones, and the finished ones still listed for a while.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace iris::server {

class Simulation;

// What the list (HTTP and UDP) shows of one simulation.
struct SimulationSummary {
    std::string name;
    uint32_t width = 0, height = 0;
    uint64_t step = 0;
    std::string state = "running";  // running | paused | finished
    size_t viewers = 0;
    std::vector<std::string> sources;
};

nlohmann::json to_json(const SimulationSummary& s);

class Registry {
public:
    explicit Registry(std::chrono::seconds keep_finished = std::chrono::seconds(60)) : keep_finished_(keep_finished) {}
    // Takes the name for this simulation; false when a connected simulation holds it.
    bool claim(const std::string& name, const std::shared_ptr<Simulation>& simulation);
    // The simulation ended: it stays listed, as finished, for `keep_finished`.
    void finish(const std::string& name, const Simulation* simulation, SimulationSummary last);
    std::shared_ptr<Simulation> find(const std::string& name) const;
    std::vector<std::shared_ptr<Simulation>> connected() const;
    std::vector<SimulationSummary> list() const;

private:
    struct Finished {
        SimulationSummary summary;
        std::chrono::steady_clock::time_point at;
    };
    mutable std::mutex mutex_;
    std::map<std::string, std::shared_ptr<Simulation>> connected_;
    mutable std::map<std::string, Finished> finished_;
    std::chrono::seconds keep_finished_;
};

}  // namespace iris::server
