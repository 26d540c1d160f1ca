// Tests across bricks, run under `mpirun -np 8` (and on one rank, where the decomposition test
// has nothing to compare and is skipped): charge conservation with particles crossing borders,
// and the same fields from one brick and from 2x2x2 bricks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "exec/rank_device.h"
#include "sim/simulation.h"
#include "sim_test_support.h"

namespace iris::sim {
namespace {

using test::mpi_rank;
using test::mpi_size;
using test::scenario_config;

// The decomposition for the MPI size: 8 -> 2x2x2, 4 -> 2x2x1, 2 -> 2x1x1, else all along x.
Int3 decomposition_for(int ranks) {
    if (ranks == 8) return {2, 2, 2};
    if (ranks == 4) return {2, 2, 1};
    return {ranks, 1, 1};
}

void gauss_law(int shape) {
    // A hot (10 keV) plasma: electrons cross several brick borders in 500 steps, and some cross
    // the periodic wrap too.
    SimConfig c = scenario_config("thermal", test::large() ? Int3{64, 64, 64} : Int3{16, 16, 16});
    c.decomposition = decomposition_for(mpi_size());
    c.temperature = 10;
    c.ppc = 4;
    c.shape = shape;
    finish_config(c, mpi_size());
    Simulation sim(c, MPI_COMM_WORLD);
    double worst = sim.gauss_residual();
    for (int n = 1; n <= 500; ++n) {
        sim.step();
        if (n % 50 == 0) worst = std::max(worst, sim.gauss_residual());
    }
    if (mpi_rank() == 0) std::printf("Gauss law (%s, %d ranks): largest residual %.3g\n", shape == 1 ? "CIC" : "TSC", mpi_size(), worst);
    EXPECT_LT(worst, 1e-5);
}

TEST(Ranks, EachRankOfAHostTakesItsOwnDevice) {
    // All ranks of this test run on one host: their local ranks are 0 .. size-1, once each, and the
    // device each takes is its local rank modulo the devices (none on a machine without CUDA).
    const int local = local_rank(MPI_COMM_WORLD);
    std::vector<int> all(static_cast<size_t>(mpi_size()));
    MPI_Allgather(&local, 1, MPI_INT, all.data(), 1, MPI_INT, MPI_COMM_WORLD);
    std::sort(all.begin(), all.end());
    for (int r = 0; r < mpi_size(); ++r) EXPECT_EQ(all[size_t(r)], r);
    const int device = use_device_of_local_rank(MPI_COMM_WORLD);
    EXPECT_EQ(device, cuda_device_count() == 0 ? -1 : local % cuda_device_count());
}

TEST(GaussLaw, ResidualStaysAtRoundOffTSC) { gauss_law(2); }

TEST(GaussLaw, ResidualHonoursSmoothing) {
    // Two binomial passes over J: div E follows the filtered ρ, which the residual compares with.
    SimConfig c = scenario_config("thermal", Int3{16, 16, 16});
    c.decomposition = decomposition_for(mpi_size());
    c.temperature = 10;
    c.ppc = 4;
    c.smoothing = 2;
    finish_config(c, mpi_size());
    Simulation sim(c, MPI_COMM_WORLD);
    double worst = 0;
    for (int n = 1; n <= 100; ++n) {
        sim.step();
        if (n % 25 == 0) worst = std::max(worst, sim.gauss_residual());
    }
    if (mpi_rank() == 0) std::printf("Gauss law (TSC, 2 smoothing passes, %d ranks): largest residual %.3g\n", mpi_size(), worst);
    EXPECT_LT(worst, 1e-5);
}
TEST(GaussLaw, ResidualStaysAtRoundOffCIC) { gauss_law(1); }

TEST(MovingWindow, FollowsTheLightAndKeepsThePlasma) {
    // A cold uniform plasma (laser off) in a window moving along +y over bricks split along y
    // too: every shift drops the back layer and loads a fresh one at the front, so the count
    // stays, positions stay inside the window, and the offset follows c·t past 90 % of the box.
    SimConfig c = scenario_config("lwfa", {8, 64, 8});
    c.decomposition = decomposition_for(mpi_size());
    c.laser.enabled = false;
    c.plasma_start = 0;
    c.plasma_ramp = 0;
    c.ppc = 1;
    c.moving_window = true;
    c.periodic[0] = c.periodic[2] = true;  // 8 cells across: the window's axis alone is open
    finish_config(c, mpi_size());
    Simulation sim(c, MPI_COMM_WORLD);
    const int steps = 300;
    for (int n = 0; n < steps; ++n) sim.step();
    const double dt_over_dy = c.dt * kSpeedOfLight / c.cell[1];
    const int expected = int(std::floor(steps * dt_over_dy - 0.9 * c.cells.y)) + 1;
    EXPECT_EQ(sim.info().window_offset.y, expected);
    EXPECT_GT(expected, 50);
    Species* e = sim.find_species("electrons");
    ASSERT_NE(e, nullptr);
    double count = sim.domain().sum(double(e->count()));
    EXPECT_EQ(count, 8.0 * 64 * 8);
    std::vector<int> y(size_t(e->count()));
    detail::copy(Backend::cpu, y.data(), c.backend, e->cells(1), y.size() * sizeof(int));
    const Layout& l = sim.fields().layout;
    for (int v : y) {
        EXPECT_GE(v, l.lo.y);
        EXPECT_LT(v, l.lo.y + l.cells.y);
    }
}

TEST(Decomposition, OneBrickAndEightBricksGiveTheSameFields) {
    if (mpi_size() != 8) GTEST_SKIP() << "needs mpirun -np 8";
    SimConfig c = scenario_config("thermal", {16, 16, 16});
    c.ppc = 4;
    c.temperature = 1;
    finish_config(c, 1);
    const int steps = 100;
    // The one-brick run on rank 0 alone.
    std::vector<float> reference[3];
    if (mpi_rank() == 0) {
        Simulation one(c, MPI_COMM_SELF);
        for (int n = 0; n < steps; ++n) one.step();
        for (int a = 0; a < 3; ++a) reference[a] = test::gather_component(one, one.fields().e, a);
    }
    SimConfig d = c;
    d.decomposition = {2, 2, 2};
    Simulation eight(d, MPI_COMM_WORLD);
    for (int n = 0; n < steps; ++n) eight.step();
    double diff = 0, scale = 0;
    for (int a = 0; a < 3; ++a) {
        std::vector<float> mine = test::gather_component(eight, eight.fields().e, a);
        if (mpi_rank() != 0) continue;
        for (size_t i = 0; i < mine.size(); ++i) {
            diff = std::max(diff, double(std::fabs(mine[i] - reference[a][i])));
            scale = std::max(scale, double(std::fabs(reference[a][i])));
        }
    }
    if (mpi_rank() == 0) {
        std::printf("decomposition: max |E(8 ranks) - E(1 rank)| / max |E| = %.3g after %d steps\n", diff / scale, steps);
        EXPECT_GT(scale, 0);
        EXPECT_LT(diff / scale, 1e-4);
    }
}

}  // namespace
}  // namespace iris::sim
