// One connected simulation: its TCP session (framed messages, PROTOCOL.md §1) and everything the
// server knows of it — introduction, scene and state, the latest frame — and its viewers.
//
// All state lives on the session's strand; viewers call in from their own strands through the
// public functions, which post and return. Outgoing messages to the simulation are numbered in the
// order they are queued (the "seq" of Ack, compared with a frame's "applied").
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include <array>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/scene.h"
#include "net/framing.h"
#include "net/payloads.h"
#include "server/registry.h"
#include "server/settings.h"
#include "server/viewer.h"

namespace iris::server {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

class Simulation : public std::enable_shared_from_this<Simulation> {
public:
    // `slot` is this connection's place under the server's connection limit, held for its life.
    Simulation(tcp::socket socket, Registry& registry, const Settings& settings, std::shared_ptr<void> slot = nullptr);
    void start();
    // Server shutdown: tell the simulation (CloseConnection), then close.
    void stop();

    // From viewers, any thread.
    void attach(std::shared_ptr<Viewer> viewer);
    void detach(const Viewer* viewer);
    void steer(std::shared_ptr<Viewer> viewer, net::Message message);
    void request_image(std::shared_ptr<Viewer> viewer, std::string format);
    void set_quality(std::shared_ptr<Viewer> viewer, int quality, bool adaptive);

    SimulationSummary summary() const;

    static constexpr size_t kMaxQueuedBytes = 16u << 20;  // to the simulation, before refusing steering
    static constexpr size_t kMaxSources = 256;

private:
    void read();
    void on_read(size_t bytes);
    void handle(net::Message message);
    void introduce(const net::Message& message);
    void on_frame(const net::Message& message);
    void queue(const net::Message& message);
    void write();
    void reply_error(const std::string& line);
    void finish(const std::string& why);
    void release_buffers();
    void broadcast(const nlohmann::json& message);
    void send_to(const std::shared_ptr<Viewer>& viewer, const nlohmann::json& message);
    nlohmann::json simulation_message() const;
    void preview_for_camera();
    void send_stream_settings(bool preview);
    void update_summary();
    void log(const std::string& line);

    std::shared_ptr<void> slot_;
    tcp::socket socket_;
    asio::strand<asio::any_io_executor> strand_;
    Registry& registry_;
    const Settings& settings_;
    asio::steady_timer preview_timer_;
    asio::steady_timer introduction_timer_;  // a connection that never names itself is let go

    // Both are given back once the connection is finished and no read is under way: a finished
    // simulation lives on while a viewer keeps its session (a browser tab left open).
    std::vector<uint8_t> read_buffer_ = std::vector<uint8_t>(size_t(1) << 18);
    net::FrameDecoder decoder_;
    bool reading_ = false;
    std::deque<std::shared_ptr<std::vector<uint8_t>>> outgoing_;
    size_t outgoing_bytes_ = 0;
    bool writing_ = false, close_after_write_ = false, finished_ = false;
    bool goodbye_ = false;  // the simulation said it ended (CloseConnection, or SimState finished)
    std::string close_reason_;
    uint64_t sent_ = 0;  // messages queued to the simulation on this connection
    std::string peer_;

    std::string name_;
    uint32_t width_ = 0, height_ = 0;
    uint64_t step_ = 0;
    std::vector<std::string> sources_;
    std::array<float, 6> area_{};
    bool have_area_ = false;
    std::string scene_text_;
    Scene scene_;
    net::SimState state_;
    bool have_state_ = false;
    Bytes latest_frame_;
    std::deque<std::chrono::steady_clock::time_point> frame_times_;  // the last second's

    std::vector<std::weak_ptr<Viewer>> viewers_;
    struct Request {
        std::weak_ptr<Viewer> viewer;
        std::chrono::steady_clock::time_point at;
    };
    std::map<uint32_t, Request> requests_;  // RequestImage numbers awaiting a frame
    uint32_t next_request_ = 1;
    int quality_;
    bool adaptive_ = true, previewing_ = false;
    uint64_t errors_logged_ = 0;

    mutable std::mutex summary_mutex_;
    SimulationSummary summary_;
};

}  // namespace iris::server
