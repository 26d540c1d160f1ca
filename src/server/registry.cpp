#include "server/registry.h"

#include "server/simulation.h"

namespace iris::server {

nlohmann::json to_json(const SimulationSummary& s) {
    return {{"name", s.name}, {"width", s.width}, {"height", s.height}, {"step", s.step},
            {"state", s.state}, {"viewers", s.viewers}, {"sources", s.sources}};
}

bool Registry::claim(const std::string& name, const std::shared_ptr<Simulation>& simulation) {
    std::lock_guard lock(mutex_);
    if (connected_.count(name)) return false;
    connected_[name] = simulation;
    finished_.erase(name);  // a run that reconnects under its name replaces its finished entry
    return true;
}

void Registry::finish(const std::string& name, const Simulation* simulation, SimulationSummary last, bool lost) {
    std::lock_guard lock(mutex_);
    auto it = connected_.find(name);
    if (it == connected_.end() || it->second.get() != simulation) return;
    connected_.erase(it);
    last.state = lost ? "lost" : "finished";
    last.viewers = 0;
    finished_[name] = {std::move(last), std::chrono::steady_clock::now()};
}

std::shared_ptr<Simulation> Registry::find(const std::string& name) const {
    std::lock_guard lock(mutex_);
    auto it = connected_.find(name);
    return it == connected_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<Simulation>> Registry::connected() const {
    std::lock_guard lock(mutex_);
    std::vector<std::shared_ptr<Simulation>> out;
    for (auto& [name, simulation] : connected_) out.push_back(simulation);
    return out;
}

std::vector<SimulationSummary> Registry::list() const {
    std::vector<std::shared_ptr<Simulation>> live;
    std::vector<SimulationSummary> out;
    {
        std::lock_guard lock(mutex_);
        auto now = std::chrono::steady_clock::now();
        for (auto it = finished_.begin(); it != finished_.end();)
            it = now - it->second.at > keep_finished_ ? finished_.erase(it) : std::next(it);
        for (auto& [name, simulation] : connected_) live.push_back(simulation);
        for (auto& [name, finished] : finished_) out.push_back(finished.summary);
    }
    // Summaries have a lock of their own; not taken under the registry's.
    for (auto& simulation : live) out.push_back(simulation->summary());
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    return out;
}

}  // namespace iris::server
