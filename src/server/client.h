// The client side of the HTTP port, for iris-client and the tests: one GET, and a WebSocket
// session on one simulation driven from the calling thread with deadlines (no thread of its own).
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <deque>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "net/payloads.h"

namespace iris::server {

// GET http://host:port/target; returns the body, sets `status`. With a token, the request shows it
// ("Authorization: Bearer T"): the server then answers even while this address has its share of
// connections. Throws iris::Error when the server cannot be reached.
std::string http_get(const std::string& host, uint16_t port, const std::string& target, int* status = nullptr,
                     const std::string& token = "");

// "http://HOST:PORT" (or "HOST:PORT") into its parts; throws iris::Error on anything else.
void parse_server_url(const std::string& url, std::string& host, uint16_t& port);

// A binary WebSocket message as a frame: u32 header length, JSON header, encoded image.
struct ClientFrame {
    net::ImageHeader header;
    nlohmann::json header_json;
    std::string bytes;  // the encoded JPEG or PNG
};
ClientFrame parse_client_frame(const std::string& binary);  // throws net::ProtocolError

class ViewerClient {
public:
    struct Incoming {
        bool text = true;
        std::string data;
    };
    // Connects and upgrades; throws iris::Error with the HTTP status when refused.
    ViewerClient(const std::string& host, uint16_t port, const std::string& sim, const std::string& token = "",
                 std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
    ~ViewerClient();
    void send(const nlohmann::json& message);
    void send_raw(const std::string& data, bool text = true);
    // The next message, or nothing when `timeout` passes or the session is closed.
    std::optional<Incoming> receive(std::chrono::milliseconds timeout);
    // The next text message of this "type" (others are skipped), or nothing.
    std::optional<nlohmann::json> receive_type(const std::string& type, std::chrono::milliseconds timeout);
    // The next frame, or nothing.
    std::optional<ClientFrame> receive_frame(std::chrono::milliseconds timeout);
    bool closed() const { return closed_; }
    std::string close_reason() const { return close_reason_; }
    void close();

private:
    void start_read();
    bool run_until(std::chrono::steady_clock::time_point deadline, const std::function<bool()>& done);

    boost::asio::io_context io_;
    boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
    boost::beast::flat_buffer buffer_;
    std::deque<Incoming> inbox_;
    bool reading_ = false, closed_ = false;
    std::string close_reason_;
};

}  // namespace iris::server
