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

#include "server/registry.h"
#include "server/settings.h"
#include "server/simulation.h"
#include "server/viewer.h"

namespace iris::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;

class ViewerSession;

// What the HTTP side of one server shares.
struct WebContext {
    WebContext(Registry& r, const Settings& s) : registry(r), settings(s) {}
    Registry& registry;
    const Settings& settings;
    std::mutex mutex;
    std::vector<std::weak_ptr<ViewerSession>> viewers;  // for closing them at shutdown
    void add(const std::shared_ptr<ViewerSession>& viewer);
    std::vector<std::shared_ptr<ViewerSession>> live();
};

constexpr size_t kMaxRequestBytes = 64 * 1024;   // HTTP headers, and bodies
constexpr size_t kMaxTextMessage = 1u << 20;     // WebSocket text from clients
constexpr size_t kMaxQueuedTexts = 1024;         // to one viewer; beyond it the viewer is too slow

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    HttpSession(tcp::socket socket, WebContext& context);
    void run();

private:
    void read();
    void on_read(beast::error_code ec);
    void upgrade(http::request<http::string_body> request);
    http::response<http::string_body> answer(const http::request<http::string_body>& request);
    void respond(http::response<http::string_body> response);

    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    std::optional<http::request_parser<http::string_body>> parser_;
    WebContext& context_;
};

class ViewerSession : public Viewer, public std::enable_shared_from_this<ViewerSession> {
public:
    ViewerSession(beast::tcp_stream stream, std::shared_ptr<Simulation> simulation, bool may_steer);
    void run(http::request<http::string_body> request);
    void send_text(Text text) override;
    void send_frame(Bytes frame, bool requested) override;
    bool may_steer() const override { return may_steer_; }
    // Server shutdown: a WebSocket close.
    void close();

private:
    void read();
    void handle(const std::string& text);
    void reply_error(const std::string& line);
    void write();
    void end();

    websocket::stream<beast::tcp_stream> ws_;
    beast::flat_buffer buffer_;
    std::shared_ptr<Simulation> simulation_;
    const bool may_steer_;
    std::deque<Text> texts_;
    Bytes frame_, requested_;
    bool open_ = false, writing_ = false, ended_ = false;
    uint64_t errors_ = 0;
};

}  // namespace iris::server
