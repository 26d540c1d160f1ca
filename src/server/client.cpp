#include "server/client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/http.hpp>

#include <cstring>

#include "core/error.h"

namespace iris::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using json = nlohmann::json;

void parse_server_url(const std::string& url, std::string& host, uint16_t& port) {
    std::string rest = url;
    if (rest.rfind("http://", 0) == 0) rest = rest.substr(7);
    else if (rest.find("://") != std::string::npos) throw Error("--server " + url + ": expected http://HOST:PORT");
    while (!rest.empty() && rest.back() == '/') rest.pop_back();
    size_t colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0 || rest.find('/') != std::string::npos) throw Error("--server " + url + ": expected http://HOST:PORT");
    host = rest.substr(0, colon);
    if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
    char* end = nullptr;
    long p = std::strtol(rest.c_str() + colon + 1, &end, 10);
    if (*end || p < 1 || p > 65535) throw Error("--server " + url + ": bad port");
    port = uint16_t(p);
}

std::string http_get(const std::string& host, uint16_t port, const std::string& target, int* status, const std::string& token) {
    asio::io_context io;
    beast::tcp_stream stream(io);
    beast::error_code ec;
    tcp::resolver resolver(io);
    auto endpoints = resolver.resolve(host, std::to_string(port), ec);
    if (ec) throw Error("cannot resolve " + host + ": " + ec.message());
    stream.expires_after(std::chrono::seconds(10));
    stream.connect(endpoints, ec);
    if (ec) throw Error("cannot connect to " + host + ":" + std::to_string(port) + ": " + ec.message());
    http::request<http::empty_body> request{http::verb::get, target, 11};
    request.set(http::field::host, host);
    request.set(http::field::user_agent, "iris-client");
    if (!token.empty()) request.set(http::field::authorization, "Bearer " + token);
    http::write(stream, request, ec);
    beast::flat_buffer buffer;
    http::response_parser<http::string_body> parser;
    parser.body_limit(64u << 20);
    if (!ec) http::read(stream, buffer, parser, ec);
    if (ec) throw Error("GET " + target + ": " + ec.message());
    if (status) *status = int(parser.get().result_int());
    stream.socket().shutdown(tcp::socket::shutdown_both, ec);
    return parser.get().body();
}

ClientFrame parse_client_frame(const std::string& binary) {
    if (binary.size() < 4) throw net::ProtocolError("frame: shorter than its header length");
    uint32_t length;
    std::memcpy(&length, binary.data(), 4);
    if (length > binary.size() - 4) throw net::ProtocolError("frame: header length runs past the message");
    ClientFrame f;
    f.header_json = net::parse_json_object(std::string_view(binary).substr(4, length), "frame header");
    f.header = net::image_header_from_json(f.header_json);
    f.bytes = binary.substr(4 + length);
    if (f.bytes.size() != f.header.bytes) throw net::ProtocolError("frame: header and image sizes differ");
    return f;
}

namespace {
// Beast's handshake drops the response of a declined upgrade; ask once more by hand to learn
// the server's status and its one-line reason.
std::string declined_reason(const std::string& host, uint16_t port, const std::string& target) {
    try {
        asio::io_context io;
        beast::tcp_stream stream(io);
        tcp::resolver resolver(io);
        stream.expires_after(std::chrono::seconds(5));
        stream.connect(resolver.resolve(host, std::to_string(port)));
        http::request<http::empty_body> request{http::verb::get, target, 11};
        request.set(http::field::host, host);
        request.set(http::field::upgrade, "websocket");
        request.set(http::field::connection, "upgrade");
        request.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
        request.set(http::field::sec_websocket_version, "13");
        http::write(stream, request);
        beast::flat_buffer buffer;
        http::response<http::string_body> response;
        http::read(stream, buffer, response);
        std::string body = response.body();
        while (!body.empty() && body.back() == '\n') body.pop_back();
        return std::to_string(response.result_int()) + " " + body;
    } catch (const std::exception& e) {
        return std::string("the server declined the upgrade");
    }
}
}  // namespace

ViewerClient::ViewerClient(const std::string& host, uint16_t port, const std::string& sim, const std::string& token,
                           std::chrono::milliseconds timeout)
    : ws_(io_) {
    beast::error_code ec;
    tcp::resolver resolver(io_);
    auto endpoints = resolver.resolve(host, std::to_string(port), ec);
    if (ec) throw Error("cannot resolve " + host + ": " + ec.message());
    auto& lowest = beast::get_lowest_layer(ws_);
    lowest.expires_after(timeout);
    lowest.connect(endpoints, ec);
    if (ec) throw Error("cannot connect to " + host + ":" + std::to_string(port) + ": " + ec.message());
    lowest.socket().set_option(tcp::no_delay(true), ec);
    std::string target = "/ws?sim=" + sim + (token.empty() ? "" : "&token=" + token);
    websocket::response_type response;
    ws_.read_message_max(80u << 20);
    ws_.handshake(response, host + ":" + std::to_string(port), target, ec);
    if (ec) {
        std::string why = ec == websocket::error::upgrade_declined ? declined_reason(host, port, target) : ec.message();
        while (!why.empty() && why.back() == '\n') why.pop_back();
        throw Error("connect to simulation " + sim + ": " + why);
    }
    lowest.expires_never();
}

ViewerClient::~ViewerClient() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
}

void ViewerClient::start_read() {
    if (reading_ || closed_) return;
    reading_ = true;
    ws_.async_read(buffer_, [this](beast::error_code ec, size_t) {
        reading_ = false;
        if (ec) {
            closed_ = true;
            close_reason_ = ec == websocket::error::closed ? std::string(ws_.reason().reason) : ec.message();
            return;
        }
        inbox_.push_back({ws_.got_text(), beast::buffers_to_string(buffer_.data())});
        buffer_.consume(buffer_.size());
        start_read();
    });
}

bool ViewerClient::run_until(std::chrono::steady_clock::time_point deadline, const std::function<bool()>& done) {
    while (!done()) {
        if (io_.stopped()) io_.restart();
        if (io_.run_one_until(deadline) == 0 && std::chrono::steady_clock::now() >= deadline) return done();
    }
    return true;
}

void ViewerClient::send_raw(const std::string& data, bool text) {
    if (closed_) throw Error("the session is closed");
    start_read();
    bool done = false;
    beast::error_code error;
    ws_.text(text);
    ws_.async_write(asio::buffer(data), [&](beast::error_code ec, size_t) {
        error = ec;
        done = true;
    });
    run_until(std::chrono::steady_clock::now() + std::chrono::seconds(30), [&] { return done; });
    if (!done || error) throw Error("send: " + (done ? error.message() : std::string("timed out")));
}

void ViewerClient::send(const json& message) { send_raw(message.dump(), true); }

std::optional<ViewerClient::Incoming> ViewerClient::receive(std::chrono::milliseconds timeout) {
    start_read();
    run_until(std::chrono::steady_clock::now() + timeout, [&] { return !inbox_.empty() || closed_; });
    if (inbox_.empty()) return std::nullopt;
    Incoming in = std::move(inbox_.front());
    inbox_.pop_front();
    return in;
}

std::optional<json> ViewerClient::receive_type(const std::string& type, std::chrono::milliseconds timeout) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        auto in = receive(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
        if (!in) return std::nullopt;
        if (!in->text) continue;
        json j = json::parse(in->data, nullptr, false);
        if (j.is_object() && j.value("type", "") == type) return j;
    }
    return std::nullopt;
}

std::optional<ClientFrame> ViewerClient::receive_frame(std::chrono::milliseconds timeout) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        auto in = receive(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
        if (!in) return std::nullopt;
        if (!in->text) return parse_client_frame(in->data);
    }
    return std::nullopt;
}

void ViewerClient::close() {
    if (closed_) return;
    bool done = false;
    ws_.async_close(websocket::close_code::normal, [&](beast::error_code) { done = true; });
    run_until(std::chrono::steady_clock::now() + std::chrono::seconds(2), [&] { return done; });
    closed_ = true;
}

}  // namespace iris::server
