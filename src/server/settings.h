// What every session of one server shares: access rules, where the web client lives, the addresses
// that go into the lists, and every limit (docs/SECURITY.md "Limits" lists them with their reasons).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "net/image_codec.h"

namespace iris::server {

// Who may open a WebSocket session (--viewers).
enum class ViewerAccess {
    all,    // anyone may watch; only the token steers
    token,  // only clients with the token, who may also steer
};

struct Settings {
    std::string bind = "127.0.0.1";
    uint16_t sim_port = 0, http_port = 0;
    int info_port = -1;             // -1: no UDP list
    std::string token;              // required to steer
    std::string sim_secret;         // a simulation must present it (Authenticate) before its VisName
    ViewerAccess viewers = ViewerAccess::all;
    // Origins (scheme://host[:port]) whose pages may open WebSocket sessions and whose host names
    // the server answers to, beyond the origin it serves and loopback; "*" admits any.
    std::vector<std::string> allowed_origins;
    std::string web_dir;            // the browser client's files ("" = none)
    std::string uri_host;           // host named in VisRivURI
    int quality = 85;               // JPEG quality when the camera rests
    int preview_quality = 60;       // and while it moves
    int preview_scale = 2;
    int preview_hold_ms = 250;      // preview lasts this long after the last camera message
    int io_threads = 2;
    net::FrameCheck frame_check = net::FrameCheck::structure;  // --check-frames

    // The simulation port.
    int max_simulations = 256;            // authenticated simulation connections
    int max_unauthenticated = 32;         // connections that have not yet authenticated, all peers
    int unauthenticated_per_peer = 4;     // of them from one address (beyond: its oldest is let go)
    double introductions_per_s = 10;      // new connections from one address, sustained
    double introduction_burst = 20;       // and at once
    int introduction_timeout_ms = 10000;  // Authenticate and VisName must come within this
    int message_timeout_ms = 30000;       // a message, once begun, must be complete within this
    size_t max_buffered_bytes = size_t(1) << 30;  // messages being received, all simulations together
    double errors_per_s = 2, error_burst = 10;    // a simulation's Error lines forwarded to its viewers
    double log_lines_per_s = 5, log_burst = 20;   // lines one peer may put into the server's log

    // The HTTP port.
    int max_clients = 4096;          // connections on the HTTP port (WebSocket sessions included)
    int reserved_clients = -1;       // of them only for clients with the token (-1: an eighth)
    int clients_per_peer = 64;       // connections without the token from one address
    int probation = 64;              // over those: connections that must show the token at once
    int probation_timeout_ms = 2000; // (in their first request, within this)
    int request_timeout_ms = 10000;  // an HTTP request, headers and body, from the connection or the previous answer
    int watch_lifetime_s = 3600;     // a WebSocket session without the token (0: no limit)
    size_t viewer_queue_bytes = 4u << 20;  // text messages queued to one client (also at most 1024)
    int image_request_timeout_ms = 10000;  // a requested image not come by then is given up
    double watcher_images_per_s = 2, watcher_image_burst = 4;  // RequestImage of watchers, per simulation
    double refusals_per_s = 20, refusal_burst = 100;  // refused messages of one session before it is let go

    // The UDP list.
    size_t info_reply_bytes = 8192;        // one reply at most (the URIs that fit)
    double info_replies_per_s = 5, info_reply_burst = 10;   // to one address
    double info_replies_total_per_s = 50;  // to everybody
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
    int max() const { return max_; }

private:
    std::shared_ptr<std::atomic<int>> open_ = std::make_shared<std::atomic<int>>(0);
    int max_;
};

}  // namespace iris::server
