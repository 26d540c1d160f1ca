#include "server/sessions.h"

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "net/payloads.h"
#include "net/secret.h"
#include "server/access.h"
#include "server/requests.h"

namespace iris::server {

using json = nlohmann::json;
using net::MessageId;

namespace {

std::string percent_decode(std::string_view s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(uint8_t(s[i + 1])) && std::isxdigit(uint8_t(s[i + 2]))) {
            out.push_back(char(std::stoi(std::string(s.substr(i + 1, 2)), nullptr, 16)));
            i += 2;
        } else {
            out.push_back(s[i] == '+' ? ' ' : s[i]);
        }
    }
    return out;
}

std::string query_value(std::string_view target, const std::string& key) {
    size_t q = target.find('?');
    if (q == std::string_view::npos) return "";
    std::string_view query = target.substr(q + 1);
    while (!query.empty()) {
        size_t amp = query.find('&');
        std::string_view pair = query.substr(0, amp);
        size_t eq = pair.find('=');
        if (pair.substr(0, eq) == key) return eq == std::string_view::npos ? "" : percent_decode(pair.substr(eq + 1));
        if (amp == std::string_view::npos) break;
        query = query.substr(amp + 1);
    }
    return "";
}

std::string_view path_of(std::string_view target) { return target.substr(0, target.find('?')); }

const char* mime_type(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    if (ext == ".html" || ext == ".htm") return "text/html; charset=utf-8";
    if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
    if (ext == ".css") return "text/css; charset=utf-8";
    if (ext == ".json" || ext == ".map") return "application/json";
    if (ext == ".svg") return "image/svg+xml";
    if (ext == ".png") return "image/png";
    if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
    if (ext == ".ico") return "image/x-icon";
    if (ext == ".wasm") return "application/wasm";
    if (ext == ".txt" || ext == ".md") return "text/plain; charset=utf-8";
    return "application/octet-stream";
}

// Every answer: the server's name and the security headers (access.h).
void decorate(http::response<http::string_body>& r, const http::request<http::string_body>& request) {
    r.set(http::field::server, "iris-server");
    for (const auto& [name, value] : security_headers(request[http::field::host])) r.set(name, value);
}

http::response<http::string_body> plain(http::status status, const http::request<http::string_body>& request, std::string body) {
    http::response<http::string_body> r{status, request.version()};
    decorate(r, request);
    r.set(http::field::content_type, "text/plain; charset=utf-8");
    r.keep_alive(request.keep_alive());
    r.body() = net::one_line(body) + "\n";
    r.prepare_payload();
    return r;
}

http::response<http::string_body> refusal(http::status status, const http::request<http::string_body>& request, std::string body) {
    auto r = plain(status, request, std::move(body));
    r.keep_alive(false);
    return r;
}

// A file under the web folder, or nothing: the path must stay inside it after resolving links.
std::optional<std::filesystem::path> web_file(const std::string& root, std::string_view path) {
    if (root.empty() || path.empty() || path[0] != '/') return std::nullopt;
    std::string relative(path.substr(1));
    if (relative.empty() || relative.back() == '/') relative += "index.html";
    if (relative.find("..") != std::string::npos || relative.find('\\') != std::string::npos ||
        relative.find('%') != std::string::npos || relative.find('\0') != std::string::npos)
        return std::nullopt;
    std::error_code ec;
    std::filesystem::path base = std::filesystem::canonical(root, ec);
    if (ec) return std::nullopt;
    std::filesystem::path file = std::filesystem::weakly_canonical(base / relative, ec);
    if (ec) return std::nullopt;
    auto [b, f] = std::mismatch(base.begin(), base.end(), file.begin(), file.end());
    if (b != base.end()) return std::nullopt;
    if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
    return file;
}

}  // namespace

void WebContext::add(const std::shared_ptr<ViewerSession>& viewer) {
    std::lock_guard lock(mutex);
    std::erase_if(viewers, [](const auto& w) { return w.expired(); });
    viewers.push_back(viewer);
}

std::vector<std::shared_ptr<ViewerSession>> WebContext::live() {
    std::lock_guard lock(mutex);
    std::vector<std::shared_ptr<ViewerSession>> out;
    for (auto& w : viewers)
        if (auto v = w.lock()) out.push_back(v);
    return out;
}

// --- HTTP ----------------------------------------------------------------------------------------

HttpSession::HttpSession(tcp::socket socket, WebContext& context, std::shared_ptr<void> slot, std::shared_ptr<void> peer_slot)
    : slot_(std::move(slot)), peer_slot_(std::move(peer_slot)), stream_(std::move(socket)), context_(context),
      on_probation_(!peer_slot_) {}

void HttpSession::run() {
    asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->read(); });
}

void HttpSession::evict() {
    asio::post(stream_.get_executor(), [self = shared_from_this()] {
        if (!self->on_probation_) return;  // it showed the token meanwhile
        beast::error_code ec;
        self->stream_.socket().close(ec);  // the read under way ends (operation_aborted)
    });
}

void HttpSession::read() {
    parser_.emplace();
    parser_->header_limit(kMaxRequestBytes);
    parser_->body_limit(kMaxRequestBytes);
    // The whole request, headers and body, must come within the deadline: a client that sends
    // nothing, or a byte now and then, is let go. One on probation has much less time.
    const Settings& s = context_.settings;
    stream_.expires_after(std::chrono::milliseconds(on_probation_ ? s.probation_timeout_ms : s.request_timeout_ms));
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
}

void HttpSession::on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == asio::error::operation_aborted ||
        ec == asio::error::connection_reset) {
        stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        return;
    }
    if (ec) {
        // A request over the limits or not HTTP: one answer, then the connection closes.
        http::request<http::string_body> none;
        auto r = plain(ec == http::error::header_limit || ec == http::error::body_limit ? http::status::payload_too_large
                                                                                         : http::status::bad_request,
                       none, "bad request: " + ec.message());
        r.keep_alive(false);
        return respond(std::move(r));
    }
    http::request<http::string_body> request = parser_->release();
    const Settings& settings = context_.settings;
    if (!host_allowed(request[http::field::host], settings))
        return respond(refusal(http::status::forbidden, request,
                               "Host " + std::string(request[http::field::host]) +
                                   " is not a name of this server (a page may be rebinding a DNS name to it); "
                                   "iris-server --allowed-origin http://NAME:PORT serves it"));
    const bool upgrading = websocket::is_upgrade(request) && path_of(request.target()) == "/ws";
    // The token a request shows: in the WebSocket URL, or as a bearer (iris-client, scripts).
    std::string token = upgrading || path_of(request.target()) == "/api/frame" ? query_value(request.target(), "token") : "";
    if (token.empty()) token = bearer_token(request[http::field::authorization]);
    const bool with_token = !token.empty() && net::same_secret(token, settings.token);
    if (!token.empty() && !with_token) return respond(refusal(http::status::forbidden, request, "wrong token"));
    if (on_probation_) {
        if (!with_token)
            return respond(refusal(http::status::service_unavailable, request,
                                   "too many connections without the token from this address (at most " +
                                       std::to_string(settings.clients_per_peer) + "); close some, or show the token"));
        on_probation_ = false;
        context_.probation.leave(this);
    }
    if (with_token) peer_slot_.reset();  // a client with the token no longer counts against its address
    if (upgrading) return upgrade(std::move(request), with_token);
    respond(answer(request, with_token));
}

// GET /api/frame?sim=NAME: the latest streamed picture of a simulation, for the gallery. It shows
// what a watcher's WebSocket would, so it asks what a watcher is asked: the token where only
// clients with it are admitted.
http::response<http::string_body> HttpSession::picture(const http::request<http::string_body>& request, bool with_token) {
    if (context_.settings.viewers == ViewerAccess::token && !with_token)
        return refusal(http::status::forbidden, request, "this server admits only clients with the token");
    const std::string name = query_value(request.target(), "sim");
    std::shared_ptr<Simulation> simulation = context_.registry.find(name);
    if (!simulation) return plain(http::status::not_found, request, "no simulation named '" + name + "' is connected");
    Simulation::Picture p = simulation->latest_picture();
    if (!p.frame) return plain(http::status::not_found, request, "no picture of '" + name + "' yet");
    http::response<http::string_body> r{http::status::ok, request.version()};
    decorate(r, request);
    r.set(http::field::content_type, p.format == "png" ? "image/png" : "image/jpeg");
    r.set(http::field::cache_control, "no-store");
    r.set("X-Iris-Step", std::to_string(p.step));
    r.keep_alive(request.keep_alive());
    r.body().assign(reinterpret_cast<const char*>(p.frame->data()) + p.offset, p.frame->size() - p.offset);
    r.prepare_payload();
    if (request.method() == http::verb::head) r.body().clear();
    return r;
}

http::response<http::string_body> HttpSession::answer(const http::request<http::string_body>& request, bool with_token) {
    std::string_view path = path_of(request.target());
    if (request.method() != http::verb::get && request.method() != http::verb::head)
        return plain(http::status::not_found, request, "not found");
    if (path == "/api/simulations") {
        json list = json::array();
        for (const SimulationSummary& s : context_.registry.list()) list.push_back(to_json(s));
        http::response<http::string_body> r{http::status::ok, request.version()};
        decorate(r, request);
        r.set(http::field::content_type, "application/json");
        r.set(http::field::cache_control, "no-store");
        r.keep_alive(request.keep_alive());
        r.body() = list.dump();
        r.prepare_payload();
        return r;
    }
    if (path == "/api/frame") return picture(request, with_token);
    if (path == "/ws") return plain(http::status::bad_request, request, "/ws takes a WebSocket upgrade");
    std::optional<std::filesystem::path> file = web_file(context_.settings.web_dir, path);
    if (!file) return plain(http::status::not_found, request, "not found");
    std::error_code size_error;
    if (std::filesystem::file_size(*file, size_error) > (64u << 20)) return plain(http::status::not_found, request, "not found");
    std::ifstream in(*file, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    http::response<http::string_body> r{http::status::ok, request.version()};
    decorate(r, request);
    r.set(http::field::content_type, mime_type(*file));
    r.set(http::field::cache_control, "no-cache");
    r.keep_alive(request.keep_alive());
    r.body() = content.str();
    r.prepare_payload();
    if (request.method() == http::verb::head) r.body().clear();
    return r;
}

void HttpSession::respond(http::response<http::string_body> response) {
    auto shared = std::make_shared<http::response<http::string_body>>(std::move(response));
    http::async_write(stream_, *shared, [self = shared_from_this(), shared](beast::error_code ec, size_t) {
        if (ec || !shared->keep_alive()) {
            self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
            return;
        }
        self->read();
    });
}

void HttpSession::upgrade(http::request<http::string_body> request, bool steer) {
    std::string target(request.target());
    std::string name = query_value(target, "sim");
    const Settings& settings = context_.settings;
    // A page of another site must not watch through a visitor's browser (WebSocket has no same-origin rule).
    std::string_view origin = request[http::field::origin];
    if (!origin_allowed(origin, request[http::field::host], settings))
        return respond(refusal(http::status::forbidden, request,
                               "pages of " + std::string(origin) + " may not open sessions here; iris-server --allowed-origin " +
                                   std::string(origin) + " allows them"));
    if (settings.viewers == ViewerAccess::token && !steer)
        return respond(refusal(http::status::forbidden, request, "this server admits only clients with the token"));
    std::shared_ptr<Simulation> simulation = context_.registry.find(name);
    if (!simulation) return respond(refusal(http::status::not_found, request, "no simulation named '" + name + "' is connected"));
    stream_.expires_never();  // the WebSocket keeps its own timeouts
    auto viewer = std::make_shared<ViewerSession>(std::move(stream_), simulation, steer, std::move(slot_), std::move(peer_slot_),
                                                  settings, context_.log);
    context_.add(viewer);
    viewer->run(std::move(request));
}

// --- WebSocket -----------------------------------------------------------------------------------

ViewerSession::ViewerSession(beast::tcp_stream stream, std::shared_ptr<Simulation> simulation, bool may_steer,
                             std::shared_ptr<void> slot, std::shared_ptr<void> peer_slot, const Settings& settings, LogLimiter& log)
    : slot_(std::move(slot)), peer_slot_(std::move(peer_slot)), settings_(settings), log_(log),
      ws_(std::move(stream)), lifetime_(ws_.get_executor()), simulation_(std::move(simulation)), may_steer_(may_steer),
      refusals_(settings.refusals_per_s, settings.refusal_burst) {}

void ViewerSession::run(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& r) { r.set(http::field::server, "iris-server"); }));
    ws_.read_message_max(kMaxTextMessage);
    ws_.auto_fragment(false);
    auto shared = std::make_shared<http::request<http::string_body>>(std::move(request));
    ws_.async_accept(*shared, asio::bind_executor(ws_.get_executor(), [self = shared_from_this(), shared](beast::error_code ec) {
        if (ec) return self->end();
        self->open_ = true;
        self->simulation_->attach(self);
        if (!self->may_steer_ && self->settings_.watch_lifetime_s > 0) {
            // A watcher that answers pings would stay for ever: its place goes back after a while.
            self->lifetime_.expires_after(std::chrono::seconds(self->settings_.watch_lifetime_s));
            self->lifetime_.async_wait([self](beast::error_code wait_error) {
                if (!wait_error) self->expire();
            });
        }
        self->read();
        self->write();
    }));
}

void ViewerSession::expire() {
    if (ended_ || !open_ || closing_) return;
    closing_ = true;
    texts_.clear();
    text_bytes_ = 0;
    frame_.reset();
    requested_.reset();
    websocket::close_reason reason(websocket::close_code::try_again_later,
                                   "watching without the token ends after " + std::to_string(settings_.watch_lifetime_s) +
                                       " s; open a new session");
    // Beast holds the close frame back until a write under way is done.
    ws_.async_close(reason, [self = shared_from_this()](beast::error_code) { self->end(); });
}

void ViewerSession::read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) {
        if (ec) return self->end();  // closed, lost, or a message over the limit (WebSocket 1009)
        if (!self->ws_.got_text()) {
            self->reply_error("binary messages are not accepted; send JSON text");
        } else {
            self->handle(beast::buffers_to_string(self->buffer_.data()));
        }
        self->buffer_.consume(self->buffer_.size());
        self->read();
    });
}

void ViewerSession::reply_error(const std::string& line) {
    send_refusal(std::make_shared<const std::string>(json{{"type", "Error"}, {"message", line}}.dump()));
}

// Each refusal costs the server a parse and an answer: a client that makes it refuse messages
// faster than anyone who means to steer would (a flood of bad or unauthorised ones) is let go.
void ViewerSession::send_refusal(Text text) {
    asio::post(ws_.get_executor(), [self = shared_from_this(), text = std::move(text)] {
        if (self->ended_ || self->closing_) return;
        ++self->errors_;
        if (self->refusals_.take()) return self->enqueue(text);
        self->log_.line("viewer: letting go of a client whose messages were refused " + std::to_string(self->errors_) + " times");
        self->closing_ = true;
        self->texts_.clear();
        self->text_bytes_ = 0;
        self->ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, "too many refused messages"),
                              [self](beast::error_code) { self->end(); });
    });
}

void ViewerSession::handle(const std::string& text) {
    try {
        ClientRequest r = parse_client_request(text);
        switch (r.kind) {
        case ClientRequest::Kind::quality: return simulation_->set_quality(shared_from_this(), r.quality, r.adaptive);
        case ClientRequest::Kind::request_image: return simulation_->request_image(shared_from_this(), r.format);
        case ClientRequest::Kind::steer: return simulation_->steer(shared_from_this(), std::move(r.message));
        case ClientRequest::Kind::ignore: return;
        }
    } catch (const net::ProtocolError& e) {
        reply_error(e.what());
    }
}

void ViewerSession::send_text(Text text) {
    asio::post(ws_.get_executor(), [self = shared_from_this(), text = std::move(text)] { self->enqueue(text); });
}

void ViewerSession::enqueue(Text text) {
    if (ended_ || closing_) return;
    if (texts_.size() >= kMaxQueuedTexts || text_bytes_ + text->size() > settings_.viewer_queue_bytes) {
        // Frames are replaced, texts are not: a client this far behind is let go rather than let
        // its queue grow. A close frame would wait behind the unread data, so the connection is cut.
        log_.line("viewer: cutting off a client that does not read its messages (" + std::to_string(texts_.size()) + " messages, " +
                  std::to_string(text_bytes_) + " bytes waiting)");
        beast::error_code ec;
        beast::get_lowest_layer(ws_).socket().close(ec);
        return end();
    }
    text_bytes_ += text->size();
    texts_.push_back(std::move(text));
    write();
}

void ViewerSession::send_frame(Bytes frame, bool requested) {
    asio::post(ws_.get_executor(), [self = shared_from_this(), frame = std::move(frame), requested] {
        if (self->ended_) return;
        (requested ? self->requested_ : self->frame_) = frame;  // latest frame wins
        self->write();
    });
}

void ViewerSession::write() {
    if (!open_ || writing_ || ended_ || closing_) return;
    bool text = !texts_.empty();
    std::shared_ptr<const void> hold;
    asio::const_buffer buffer;
    if (text) {
        Text t = std::move(texts_.front());
        texts_.pop_front();
        text_bytes_ -= t->size();
        buffer = asio::buffer(*t);
        hold = t;
    } else if (requested_ || frame_) {
        Bytes b;
        if (requested_) b = std::exchange(requested_, nullptr);
        else b = std::exchange(frame_, nullptr);
        buffer = asio::buffer(*b);
        hold = b;
    } else {
        return;
    }
    writing_ = true;
    ws_.text(text);
    ws_.async_write(buffer, [self = shared_from_this(), hold](beast::error_code ec, size_t) {
        self->writing_ = false;
        if (ec) return self->end();
        self->write();
    });
}

void ViewerSession::close() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] {
        if (self->ended_ || !self->open_ || self->closing_) return;
        self->closing_ = true;
        self->texts_.clear();
        self->text_bytes_ = 0;
        self->frame_.reset();
        self->requested_.reset();
        self->ws_.async_close(websocket::close_code::going_away, [self](beast::error_code) { self->end(); });
    });
}

void ViewerSession::end() {
    if (ended_) return;
    ended_ = true;
    texts_.clear();
    text_bytes_ = 0;
    frame_.reset();
    requested_.reset();
    lifetime_.cancel();
    peer_slot_.reset();
    simulation_->detach(this);
}

}  // namespace iris::server
