// What every session of one server shares: access rules, where the web client lives, and the
// addresses that go into the lists.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace iris::server {

struct Settings {
    std::string bind = "127.0.0.1";
    uint16_t sim_port = 0, http_port = 0;
    int info_port = -1;             // -1: no UDP list
    std::string token;              // required to steer
    bool viewers_need_token = false;  // --viewers token: refuse watchers without it
    std::string web_dir;            // the browser client's files ("" = none)
    std::string uri_host;           // host named in VisRivURI
    int quality = 85;               // JPEG quality when the camera rests
    int preview_quality = 60;       // and while it moves
    int preview_scale = 2;
    int preview_hold_ms = 250;      // preview lasts this long after the last camera message
    int introduction_timeout_ms = 10000;  // a simulation connection must send VisName within this
    int request_timeout_ms = 10000;  // a requested image not come by then is given up (the simulation may drop it)
    int io_threads = 2;
    int max_simulations = 256;   // connections on the simulation port
    int max_clients = 4096;      // connections on the HTTP port (WebSocket sessions included)
};

// A count of open connections with a ceiling: a connection holds its slot for its life, and one
// over the ceiling is closed at once, so that no number of peers exhausts the server's files.
class ConnectionLimit {
public:
    explicit ConnectionLimit(int max) : max_(max) {}
    // A slot, or nullptr when `max` connections are open.
    std::shared_ptr<void> take() {
        if (open_->fetch_add(1) >= max_) {
            open_->fetch_sub(1);
            return nullptr;
        }
        auto open = open_;
        return std::shared_ptr<void>(new char, [open](void* p) {
            delete static_cast<char*>(p);
            open->fetch_sub(1);
        });
    }
    int open() const { return open_->load(); }

private:
    std::shared_ptr<std::atomic<int>> open_ = std::make_shared<std::atomic<int>>(0);
    int max_;
};

}  // namespace iris::server
