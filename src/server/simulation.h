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
#include "server/limits.h"
#include "server/registry.h"
#include "server/settings.h"
#include "server/viewer.h"

namespace iris::server {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

class Simulation;

// What the simulation port's connections share: the places of authenticated simulations, the
// connections that have not authenticated yet (oldest let go first), the bytes of messages being
// received by all of them, and one log for everything said about unauthenticated peers.
struct SimulationPort {
    explicit SimulationPort(const Settings& s)
        : authenticated(s.max_simulations),
          probation(size_t(std::max(1, s.max_unauthenticated)), size_t(std::max(1, s.unauthenticated_per_peer))),
          log(s.log_lines_per_s, s.log_burst) {}
    ConnectionLimit authenticated;
    Probation<Simulation> probation;
    std::atomic<size_t> buffered{0};
    std::atomic<int> receiving{0};  // connections with a message under way
    LogLimiter log;
};

class Simulation : public std::enable_shared_from_this<Simulation> {
public:
    // `port` may be null (a connection of its own, as in tests of the parts): then the limits of a
    // port of its own apply.
    Simulation(tcp::socket socket, Registry& registry, const Settings& settings, std::shared_ptr<SimulationPort> port = nullptr);
    void start();
    // Server shutdown: tell the simulation (CloseConnection), then close.
    void stop();
    // A newer unauthenticated connection took this one's place: let go (unless it authenticated meanwhile).
    void evict();
    // A new connection of the same run took the name back (its old connection was lost unnoticed).
    void replaced();

    // From viewers, any thread.
    void attach(std::shared_ptr<Viewer> viewer);
    void detach(const Viewer* viewer);
    void steer(std::shared_ptr<Viewer> viewer, net::Message message);
    void request_image(std::shared_ptr<Viewer> viewer, std::string format);
    void set_quality(std::shared_ptr<Viewer> viewer, int quality, bool adaptive);

    SimulationSummary summary() const;
    // The latest streamed frame's encoded picture (for the gallery's thumbnails), any thread; none
    // before the first frame and after the end.
    struct Picture {
        Bytes frame;         // the WebSocket form: header length, header, then the image
        size_t offset = 0;   // where the image starts in it
        std::string format;  // "jpeg" or "png"
        uint64_t step = 0;
    };
    Picture latest_picture() const;

    static constexpr size_t kMaxQueuedBytes = 16u << 20;  // to the simulation, before refusing steering
    static constexpr size_t kMaxSources = 64;             // of at most net::kMaxSourceBytes each

private:
    void read();
    void on_read(size_t bytes);
    void account_buffered();
    void watch_partial_message();
    void handle(net::Message message);
    void authenticate(const net::Message& message);
    void introduce(const net::Message& message);
    void refuse_and_close(const std::string& line);
    void close_gracefully();
    void drain();
    void forward_error(const std::string& line);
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

    std::shared_ptr<SimulationPort> port_;
    std::shared_ptr<void> slot_;  // among the authenticated simulations, from VisName on
    tcp::socket socket_;
    asio::strand<asio::any_io_executor> strand_;
    Registry& registry_;
    const Settings& settings_;
    asio::steady_timer preview_timer_;
    asio::steady_timer introduction_timer_;  // a connection that never authenticates and names itself is let go
    asio::steady_timer message_timer_;       // a message begun must be complete within Settings::message_timeout_ms
    asio::steady_timer read_timer_;          // reading waits here while the port's buffer budget is spent
    uint64_t messages_read_ = 0;             // whole messages taken from the stream so far
    uint64_t partial_since_ = ~uint64_t(0);  // messages_read_ when the timer was armed for a partial one
    size_t counted_ = 0;                     // this connection's bytes in port_->buffered
    bool authenticated_ = false;
    uint64_t run_ = 0;                       // of Authenticate: the run this connection belongs to
    LogLimiter log_;
    TokenBucket error_lines_, watcher_images_;
    uint64_t errors_left_out_ = 0;

    // Both are given back once the connection is finished and no read is under way: a finished
    // simulation lives on while a viewer keeps its session (a browser tab left open).
    std::vector<uint8_t> read_buffer_ = std::vector<uint8_t>(size_t(1) << 18);
    net::FrameDecoder decoder_;
    bool reading_ = false;
    std::deque<std::shared_ptr<std::vector<uint8_t>>> outgoing_;
    size_t outgoing_bytes_ = 0;
    bool writing_ = false, close_after_write_ = false, finished_ = false;
    bool goodbye_ = false;  // the simulation said it ended (CloseConnection, or SimState finished)
    bool refused_ = false;  // closing after a refusal: the peer is to read the Error first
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

    mutable std::mutex summary_mutex_;
    SimulationSummary summary_;
    Picture picture_;  // under summary_mutex_
};

}  // namespace iris::server
