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
    // running | paused | finished (the run said goodbye) | lost (its connection ended without one:
    // it crashed, was killed, or its network went; a run that reconnects is running again)
    std::string state = "running";
    size_t viewers = 0;
    std::vector<std::string> sources;
};

nlohmann::json to_json(const SimulationSummary& s);

class Registry {
public:
    explicit Registry(std::chrono::seconds keep_finished = std::chrono::seconds(60)) : keep_finished_(keep_finished) {}
    // Takes the name for this simulation; false when a connected simulation holds it.
    bool claim(const std::string& name, const std::shared_ptr<Simulation>& simulation);
    // The simulation ended (`lost`: without saying so): it stays listed, as finished or lost, for
    // `keep_finished`, and its name is free at once.
    void finish(const std::string& name, const Simulation* simulation, SimulationSummary last, bool lost = false);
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
