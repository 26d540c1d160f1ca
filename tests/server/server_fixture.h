// A real server on loopback (ephemeral ports) for one test, with helpers to wait for things.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "patience.h"
#include "server/client.h"
#include "server/server.h"

namespace iris::test {

// This process's resident memory (VmRSS), in bytes.
inline size_t resident_bytes() {
    std::ifstream status("/proc/self/status");
    std::string key;
    size_t kb = 0;
    while (status >> key)
        if (key == "VmRSS:") {
            status >> kb;
            break;
        }
    return kb * 1024;
}

using namespace std::chrono_literals;

// Whether `condition` holds within `timeout` (polled): the patience, a cut-off for what never happens.
template <class F>
bool eventually(F condition, std::chrono::milliseconds timeout = kPatience) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (condition()) return true;
        std::this_thread::sleep_for(5ms);
    }
    return condition();
}

constexpr const char* kSimSecret = "sim-secret";  // what the test simulations present (Authenticate)

inline server::Settings test_settings() {
    server::Settings s;
    s.sim_port = 0;
    s.http_port = 0;
    s.info_port = 0;
    s.token = "secret";
    s.sim_secret = kSimSecret;
    return s;
}

struct ServerFixture : ::testing::Test {
    std::unique_ptr<server::Server> server;
    void SetUp() override { start(test_settings()); }
    void start(server::Settings s) {
        server.reset();
        server = std::make_unique<server::Server>(std::move(s));
        server->start();
    }
    nlohmann::json list() { return nlohmann::json::parse(server::http_get("127.0.0.1", server->http_port(), "/api/simulations")); }
    bool listed(const std::string& name, const std::string& state = "running") {
        for (auto& s : list())
            if (s["name"] == name && (state.empty() || s["state"] == state)) return true;
        return false;
    }
    std::unique_ptr<server::ViewerClient> viewer(const std::string& sim, const std::string& token = "secret") {
        return std::make_unique<server::ViewerClient>("127.0.0.1", server->http_port(), sim, token, kPatience);
    }
};

}  // namespace iris::test
