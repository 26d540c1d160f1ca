// What every session of one server shares: access rules, where the web client lives, and the
// addresses that go into the lists.
#pragma once

#include <cstdint>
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
    int io_threads = 2;
};

}  // namespace iris::server
