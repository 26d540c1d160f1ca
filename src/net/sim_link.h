// The simulation's end of the TCP link to iris-server (PROTOCOL.md §1), without MPI: rank 0 of the
// plugin owns one. A background thread connects outward, sends, receives and reconnects, so that a
// slow or absent server never stalls the caller: every call here returns at once.
//
//  - Frames wait in a small queue; when it is full the oldest waiting frame is dropped and counted
//    (the newest frame is the one worth sending). Frames given while disconnected are dropped too.
//  - Other messages wait in a bounded queue of their own, sent before frames.
//  - After every connect, Authenticate (the run and the simulation secret) and then the
//    introduction callback's messages go out first (VisName, ImageSize, ... PROTOCOL.md §1).
//  - A connection is retried after a wait that doubles from retry_min up to retry_max (each wait
//    drawn at random from its upper half, so that many runs do not retry in step); it starts from
//    retry_min again only after the server accepted a connection (its first message that is not an
//    Error). A server that refuses the introduction (a wrong secret, a name in use) or closes at once
//    is thus asked ever more rarely; its refusal is logged once per reason (and then once a minute).
//  - Received messages are validated (as sent by the server); poll() hands out the valid ones in
//    order. An invalid one is answered with Error and still counted in applied().
//
// On rank 0 of a plugin, in outline:
//     SimLink link({.host = ip, .port = port}, [&] { std::lock_guard l(state_mutex); return introduction(); });
//     each cycle:  for (auto& r : link.poll()) apply(r.message);     // then broadcast to the ranks
//                  header.applied = link.applied(); header.dropped = link.frames_dropped();
//                  link.send_frame(make_image(header, encode_jpeg(rgb, w, h, quality)));
//     after every change of state:  link.send(make_json_text(MessageId::SceneState, scene_to_json(scene)));
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "net/framing.h"
#include "net/message.h"

namespace iris::net {

class SimLink {
public:
    struct Options {
        std::string host = "127.0.0.1";
        uint16_t port = 0;
        size_t frame_queue = 3;       // frames waiting to be sent
        size_t message_queue = 4096;  // other messages waiting to be sent
        size_t inbox_limit = 65536;   // received messages not yet polled; beyond it reading pauses
        size_t inbox_bytes = 64u << 20;  // and their payload bytes (what one poll hands over stays bounded)
        std::chrono::milliseconds retry_min{100}, retry_max{5000};
        std::string secret;  // sent in Authenticate on every connect; "" sends none (a server refuses that)
        // Where the link's few lines go (refusals); default: standard error, prefixed "iris link: ".
        std::function<void(const std::string&)> log;
    };
    // The introduction, asked for on the link's own thread after every connect: it must be safe
    // to call from there (return a copy of state guarded by the caller's mutex). It runs without
    // the link's lock, so it may take the caller's locks; messages sent meanwhile follow it.
    using Introduction = std::function<std::vector<Message>()>;

    struct Received {
        Message message;
        uint64_t seq = 0;  // its number among the messages of its connection (1, 2, ...)
    };

    SimLink(Options options, Introduction introduction);
    ~SimLink();
    SimLink(const SimLink&) = delete;
    SimLink& operator=(const SimLink&) = delete;

    // Queues a message (not an Image). Dropped and counted while disconnected or when full.
    void send(Message message);
    // Queues a frame (an Image message).
    void send_frame(Message image);
    // The valid messages received since the last call, in order.
    std::vector<Received> poll();
    // Server -> sim messages, valid or not, that poll() has handed over on the current connection:
    // the "applied" of the next frame's header.
    uint64_t applied() const;

    bool connected() const { return connected_.load(); }
    uint64_t connections() const { return connections_.load(); }  // successful connects so far
    uint64_t frames_dropped() const { return frames_dropped_.load(); }
    uint64_t messages_dropped() const { return messages_dropped_.load(); }
    uint64_t frames_sent() const { return frames_sent_.load(); }
    uint64_t attempts() const { return attempts_.load(); }    // connects tried so far
    uint64_t refusals() const { return refusals_.load(); }    // connections that ended before the server accepted them
    uint64_t run() const { return run_; }                     // this link's run, sent in Authenticate
    std::string last_error() const;

    // Sends CloseConnection and what is queued (waiting at most `linger`), then stops the thread.
    // The destructor does the same with a short linger.
    void close(std::chrono::milliseconds linger = std::chrono::milliseconds(500));

private:
    struct Outgoing {
        uint8_t header[8];
        Message message;
        size_t offset = 0;  // bytes of header + payload already written
        bool frame = false;
    };
    struct Inbound {
        Message message;
        uint64_t seq = 0;
        uint64_t connection = 0;
        bool valid = false;
    };

    void loop();
    bool connect_once();
    void wait_to_retry();
    void log(const std::string& line);
    void disconnect(const std::string& why);
    bool read_some();
    bool write_some();
    bool inbox_full_locked() const { return inbox_.size() >= options_.inbox_limit || inbox_bytes_ >= options_.inbox_bytes; }
    void wake();
    void queue_locked(Message message, bool frame);
    void set_error(const std::string& why);

    Options options_;
    Introduction introduction_;
    uint64_t run_ = 0;

    mutable std::mutex mutex_;
    std::deque<Outgoing> messages_, frames_;   // guarded by mutex_
    std::deque<Inbound> inbox_;                // guarded by mutex_
    size_t inbox_bytes_ = 0;                   // guarded by mutex_: payload bytes in inbox_
    uint64_t applied_ = 0;                     // guarded by mutex_
    uint64_t connection_ = 0;                  // guarded by mutex_: the current connection's number
    std::string last_error_;                   // guarded by mutex_
    bool closing_ = false;                     // guarded by mutex_
    bool introducing_ = false;                 // guarded by mutex_
    std::chrono::steady_clock::time_point close_deadline_;

    // Thread-owned state.
    int socket_ = -1;
    int wake_pipe_[2] = {-1, -1};
    bool have_current_ = false;
    Outgoing current_;
    uint64_t received_seq_ = 0;
    FrameDecoder decoder_;
    bool accepted_ = false;       // the server sent a message other than Error on this connection
    bool retry_pending_ = false;  // wait before the next connect
    std::chrono::milliseconds backoff_{0};
    std::string refusal_;         // the server's Error on a connection not (yet) accepted
    std::string logged_refusal_;
    std::chrono::steady_clock::time_point logged_at_;

    std::atomic<bool> connected_{false};
    std::atomic<uint64_t> connections_{0}, frames_dropped_{0}, messages_dropped_{0}, frames_sent_{0}, attempts_{0}, refusals_{0};
    std::thread thread_;
};

}  // namespace iris::net
