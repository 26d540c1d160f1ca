// What a run reports while it goes: the energy CSV of docs/SIMULATION.md, "Command line and output"
// (plus one kinetic column per species and the Gauss-law residual) and a progress line on stderr
// every few seconds.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "sim/simulation.h"

namespace iris::sim {

class EnergyLog {
public:
    // Rank 0 writes; every rank must call write() (it is collective). Throws iris::Error when the
    // file cannot be created.
    EnergyLog(const std::string& path, Simulation& sim, long long period);
    ~EnergyLog();
    EnergyLog(const EnergyLog&) = delete;
    EnergyLog& operator=(const EnergyLog&) = delete;
    bool due(uint64_t step) const { return period_ > 0 && step % uint64_t(period_) == 0; }
    void write(Simulation& sim);

private:
    FILE* file_ = nullptr;
    long long period_;
};

class Progress {
public:
    Progress(double interval_seconds, long long total_steps, bool enabled);
    void update(uint64_t step);  // prints at most once per interval
    void finish(uint64_t step);

private:
    using Clock = std::chrono::steady_clock;
    void print(uint64_t step);
    double interval_;
    long long total_;
    bool enabled_;
    Clock::time_point start_, last_;
};

}  // namespace iris::sim
