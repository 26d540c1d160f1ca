// The HTTP port's sessions (Boost.Beast, in the shape of its advanced server example): an HTTP
// session reads requests, answers the list and the static web client, and hands a WebSocket
// upgrade to a viewer session. Each session runs on a strand of its own.
#pragma once

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "server/limits.h"
#include "server/registry.h"
#include "server/settings.h"
#include "server/simulation.h"
#include "server/viewer.h"

namespace iris::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;

class ViewerSession;
class HttpSession;

// What the HTTP side of one server shares.
struct WebContext {
    WebContext(Registry& r, const Settings& s)
        : registry(r), settings(s), probation(size_t(std::max(1, s.probation)), size_t(std::max(1, s.probation))),
          log(s.log_lines_per_s, s.log_burst) {}
    Registry& registry;
    const Settings& settings;
    std::mutex mutex;
    std::vector<std::weak_ptr<ViewerSession>> viewers;  // for closing them at shutdown
    // Connections admitted over their address's share: they must show the token in their first request.
    Probation<HttpSession> probation;
    LogLimiter log;  // the HTTP port's lines, all peers together
    void add(const std::shared_ptr<ViewerSession>& viewer);
    std::vector<std::shared_ptr<ViewerSession>> live();
};

constexpr size_t kMaxRequestBytes = 64 * 1024;   // HTTP headers, and bodies
constexpr size_t kMaxTextMessage = 1u << 20;     // WebSocket text from clients
constexpr size_t kMaxQueuedTexts = 1024;         // to one viewer (and Settings::viewer_queue_bytes); beyond, it is too slow

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    // `slot`: this connection's place under the port's limit. `peer_slot`: its place among the
    // connections without the token (at most Settings::clients_per_peer of its address); none for
    // one on probation, which must show the token in its first request.
    HttpSession(tcp::socket socket, WebContext& context, std::shared_ptr<void> slot, std::shared_ptr<void> peer_slot);
    void run();
    // A newer connection took this one's place in probation: let go.
    void evict();

private:
    void read();
    void on_read(beast::error_code ec);
    void upgrade(http::request<http::string_body> request, bool with_token);
    http::response<http::string_body> answer(const http::request<http::string_body>& request, bool with_token);
    http::response<http::string_body> picture(const http::request<http::string_body>& request, bool with_token);
    void respond(http::response<http::string_body> response);

    std::shared_ptr<void> slot_;       // under the HTTP port's connection limit; passed on to a viewer
    std::shared_ptr<void> peer_slot_;  // among the connections without the token; passed on to a watcher
    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    std::optional<http::request_parser<http::string_body>> parser_;
    WebContext& context_;
    bool on_probation_;
};

class ViewerSession : public Viewer, public std::enable_shared_from_this<ViewerSession> {
public:
    ViewerSession(beast::tcp_stream stream, std::shared_ptr<Simulation> simulation, bool may_steer, std::shared_ptr<void> slot,
                  std::shared_ptr<void> peer_slot, const Settings& settings, LogLimiter& log);
    void run(http::request<http::string_body> request);
    void send_text(Text text) override;
    void send_refusal(Text text) override;
    void send_frame(Bytes frame, bool requested) override;
    bool may_steer() const override { return may_steer_; }
    // Server shutdown: a WebSocket close.
    void close();

private:
    void read();
    void handle(const std::string& text);
    void reply_error(const std::string& line);
    void enqueue(Text text);
    void write();
    void end();
    void expire();

    std::shared_ptr<void> slot_, peer_slot_;
    const Settings& settings_;
    LogLimiter& log_;
    websocket::stream<beast::tcp_stream> ws_;
    asio::steady_timer lifetime_;  // a session without the token ends after Settings::watch_lifetime_s
    beast::flat_buffer buffer_;
    std::shared_ptr<Simulation> simulation_;
    const bool may_steer_;
    std::deque<Text> texts_;
    size_t text_bytes_ = 0;  // in texts_
    Bytes frame_, requested_;
    bool open_ = false, writing_ = false, ended_ = false;
    uint64_t errors_ = 0;
    TokenBucket refusals_;
    bool closing_ = false;  // a close is under way: nothing more is queued
};

}  // namespace iris::server
