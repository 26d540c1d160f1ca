// Building blocks against their definitions: shapes, pushers, the command line, the Courant check.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "sim/config.h"
#include "sim/pusher.h"
#include "sim/shapes.h"
#include "sim_test_support.h"

namespace iris::sim {
namespace {

template <int Order>
void check_shape() {
    for (float x : {3.0f, 3.1f, 3.4999f, 3.5f, 3.75f, 4.0f - 1e-6f}) {
        float w[Shape<Order>::support];
        int first = Shape<Order>::first_node(x);
        Shape<Order>::weights(x, first, w);
        float sum = 0, moment = 0;
        for (int m = 0; m < Shape<Order>::support; ++m) {
            EXPECT_GE(w[m], 0.0f);
            sum += w[m];
            moment += w[m] * float(first + m);
        }
        EXPECT_NEAR(sum, 1.0f, 1e-6f);
        EXPECT_NEAR(moment, x, 1e-5f);  // both shapes conserve the first moment
    }
}

TEST(Shapes, WeightsSumToOneAndKeepTheCentre) {
    check_shape<1>();
    check_shape<2>();
}

TEST(Pushers, GyrationKeepsEnergyAndFrequency) {
    // u = 1 (γ = √2) in B_z = 1: relativistic cyclotron frequency 1/γ; after one period the
    // particle is back to its start momentum.
    for (Pusher kind : {Pusher::boris, Pusher::vay, Pusher::higuera_cary}) {
        Vec3 u{1, 0, 0};
        const float dt = 0.01f;
        const double period = 2 * kPi * std::sqrt(2.0);
        int steps = int(std::lround(period / dt));
        for (int n = 0; n < steps; ++n) u = push(kind, u, {0, 0, 0}, {0, 0, 1}, -0.5f * dt);
        EXPECT_NEAR(length(u), 1.0f, 1e-4f) << int(kind);
        EXPECT_NEAR(u.x, 1.0f, 2e-3f) << int(kind);
        EXPECT_NEAR(u.y, 0.0f, 2e-2f) << int(kind);
    }
}

TEST(Pushers, ExBDriftIsExactForVayAndHiguera) {
    // E_y = 0.5, B_z = 1: drift velocity E×B/B² = 0.5 along x. A particle starting at the drift
    // velocity stays there (a force-free frame) for Vay and Higuera–Cary; Boris oscillates.
    const float beta = 0.5f, gamma = 1.0f / std::sqrt(1 - beta * beta);
    for (Pusher kind : {Pusher::vay, Pusher::higuera_cary}) {
        Vec3 u{gamma * beta, 0, 0};
        for (int n = 0; n < 1000; ++n) u = push(kind, u, {0, 0.5f, 0}, {0, 0, 1}, -0.5f * 0.5f);
        EXPECT_NEAR(u.x, gamma * beta, 1e-4f) << int(kind);
        EXPECT_NEAR(u.y, 0.0f, 1e-4f) << int(kind);
    }
}

TEST(CommandLine, ScenarioDefaultsAndOverrides) {
    OptionRegistry options;
    long long period = 1;
    options.add_integer("insitu.period", "render every N steps", &period);
    SimConfig c = parse_command_line({"-g", "8", "16", "24", "--scenario", "lwfa", "--a0", "2", "--insitu.period", "5",
                                      "--periodic", "1", "0", "1", "--shape", "cic"}, options);
    EXPECT_EQ(c.scenario, "lwfa");
    EXPECT_EQ(c.cells.y, 16);
    EXPECT_DOUBLE_EQ(c.laser.a0, 2.0);
    EXPECT_DOUBLE_EQ(c.laser.wavelength, 0.8e-6);
    EXPECT_TRUE(c.laser.enabled);
    EXPECT_EQ(period, 5);
    EXPECT_TRUE(c.periodic[0]);
    EXPECT_FALSE(c.periodic[1]);
    EXPECT_EQ(c.shape, 1);
}

TEST(CommandLine, BadInputIsOneClearError) {
    OptionRegistry options;
    auto message = [&](std::vector<std::string> args) -> std::string {
        try {
            SimConfig c = parse_command_line(args, options);
            finish_config(c, 1);
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(message({"--bogus"}).find("unknown option '--bogus'"), std::string::npos);
    EXPECT_NE(message({"--ppc", "many"}).find("--ppc: 'many' is not an integer"), std::string::npos);
    EXPECT_NE(message({"--scenario", "nope"}).find("unknown scenario 'nope'"), std::string::npos);
    EXPECT_NE(message({"-d", "2", "1", "1"}).find("2 ranks, but MPI runs 1"), std::string::npos);
    EXPECT_NE(message({"--dt", "1e-15"}).find("violates the Courant condition"), std::string::npos);
    EXPECT_NE(message({"--cfl", "1.2"}).find("Courant limit"), std::string::npos);
    EXPECT_NE(message({"-g", "2", "8", "8"}).find("at least 3"), std::string::npos);
    EXPECT_EQ(message({"--scenario", "weibel", "--dt", "1e-17"}), "");
}

TEST(CommandLine, CourantLimitOfTheYeeScheme) {
    double cell[3] = {1e-7, 1e-7, 1e-7};
    EXPECT_NEAR(courant_limit(cell) * kSpeedOfLight, 1e-7 / std::sqrt(3.0), 1e-15);
}

}  // namespace
}  // namespace iris::sim
