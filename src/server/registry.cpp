#include "server/registry.h"

#include <algorithm>

#include "server/simulation.h"

namespace iris::server {

nlohmann::json to_json(const SimulationSummary& s) {
    return {{"name", s.name}, {"width", s.width}, {"height", s.height}, {"step", s.step},
            {"state", s.state}, {"viewers", s.viewers}, {"sources", s.sources}};
}

Registry::Claim Registry::claim(const std::string& name, const std::shared_ptr<Simulation>& simulation, uint64_t run,
                                std::shared_ptr<Simulation>* old) {
    std::lock_guard lock(mutex_);
    Claim result = Claim::taken;
    if (auto it = connected_.find(name); it != connected_.end()) {
        if (run == 0 || it->second.run != run) return Claim::in_use;
        if (old) *old = it->second.simulation;
        result = Claim::taken_back;
    }
    connected_[name] = {simulation, run};
    finished_.erase(name);  // a run that reconnects under its name replaces its finished entry
    return result;
}

void Registry::finish(const std::string& name, const Simulation* simulation, SimulationSummary last, bool lost) {
    std::lock_guard lock(mutex_);
    auto it = connected_.find(name);
    if (it == connected_.end() || it->second.simulation.get() != simulation) return;
    connected_.erase(it);
    last.state = lost ? "lost" : "finished";
    last.viewers = 0;
    finished_[name] = {std::move(last), std::chrono::steady_clock::now()};
    while (finished_.size() > max_finished_) {
        auto oldest = std::min_element(finished_.begin(), finished_.end(), [](const auto& a, const auto& b) { return a.second.at < b.second.at; });
        finished_.erase(oldest);
    }
}

std::shared_ptr<Simulation> Registry::find(const std::string& name) const {
    std::lock_guard lock(mutex_);
    auto it = connected_.find(name);
    return it == connected_.end() ? nullptr : it->second.simulation;
}

std::vector<std::shared_ptr<Simulation>> Registry::connected() const {
    std::lock_guard lock(mutex_);
    std::vector<std::shared_ptr<Simulation>> out;
    for (auto& [name, entry] : connected_) out.push_back(entry.simulation);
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
        for (auto& [name, entry] : connected_) live.push_back(entry.simulation);
        for (auto& [name, finished] : finished_) out.push_back(finished.summary);
    }
    // Summaries have a lock of their own; not taken under the registry's.
    for (auto& simulation : live) out.push_back(simulation->summary());
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    return out;
}

}  // namespace iris::server
