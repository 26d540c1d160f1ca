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
    // Finished and lost runs stay listed for `keep_finished`, at most `max_finished` of them (the
    // oldest go first), so that the list stays bounded however many runs come and go.
    explicit Registry(std::chrono::seconds keep_finished = std::chrono::seconds(60), size_t max_finished = 256)
        : keep_finished_(keep_finished), max_finished_(max_finished) {}
    enum class Claim {
        taken,       // the name was free
        taken_back,  // a connection of the same run held it (lost without the server noticing): `*old` is let go
        in_use,      // another run holds it
    };
    // Takes the name for this simulation, an authenticated connection of run `run`.
    Claim claim(const std::string& name, const std::shared_ptr<Simulation>& simulation, uint64_t run = 0,
                std::shared_ptr<Simulation>* old = nullptr);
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
    struct Connected {
        std::shared_ptr<Simulation> simulation;
        uint64_t run = 0;
    };
    mutable std::mutex mutex_;
    std::map<std::string, Connected> connected_;
    mutable std::map<std::string, Finished> finished_;
    std::chrono::seconds keep_finished_;
    size_t max_finished_;
};

}  // namespace iris::server
