// iris-server: the simulation port (framed TCP), the HTTP port (list, web client, WebSocket), and
// the optional UDP list. Bound at construction (port 0 picks a free one); served by a pool of
// threads in the background until stop().
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include <array>
#include <memory>
#include <thread>
#include <vector>

#include "server/limits.h"
#include "server/registry.h"
#include "server/settings.h"

namespace iris::server {

struct WebContext;
struct SimulationPort;

class Server {
public:
    // Clamps the connection limits to the descriptors the process may open (limits() says what it
    // did), binds every port; throws iris::Error naming the port that cannot be bound. Without a
    // simulation secret it makes one (settings().sim_secret).
    explicit Server(Settings settings);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    uint16_t sim_port() const { return settings_.sim_port; }
    uint16_t http_port() const { return settings_.http_port; }
    int info_port() const { return settings_.info_port; }
    const Settings& settings() const { return settings_; }
    Registry& registry() { return registry_; }
    // The line saying how the connection limits were clamped to the descriptor limit ("" if not).
    const std::string& clamped() const { return clamped_; }
    long descriptors() const { return descriptors_; }

    void start();
    // Tells every simulation (CloseConnection) and viewer (WebSocket close), waits briefly for
    // that to go out, and stops the threads. Safe to call more than once.
    void stop();

private:
    void accept_simulations();
    void accept_http();
    // After an accept failed for want of descriptors or memory: wait, then accept again (with the
    // wait doubling up to a second), instead of failing again at once and again, a core spinning.
    bool back_off(const boost::system::error_code& ec, boost::asio::steady_timer& timer, std::chrono::milliseconds& wait,
                  void (Server::*again)(), const char* port);
    void receive_info();

    std::string clamped_;  // (before settings_: its initialiser writes these)
    long descriptors_ = 0;
    Settings settings_;
    // Before the registry: its simulations hold sockets and timers of io_, and members go in the
    // reverse order (with io_ first, a simulation still listed at shutdown outlived its timers'
    // service: ThreadSanitizer reported the use after free beside a CPU hog).
    boost::asio::io_context io_;
    Registry registry_;
    boost::asio::ip::tcp::acceptor sim_acceptor_, http_acceptor_;
    boost::asio::ip::udp::socket info_socket_;
    boost::asio::strand<boost::asio::io_context::executor_type> listen_strand_;  // acceptors, UDP socket
    boost::asio::ip::udp::endpoint info_peer_;
    std::array<uint8_t, 512> info_buffer_;
    boost::asio::steady_timer sim_backoff_, http_backoff_;
    std::chrono::milliseconds sim_wait_{0}, http_wait_{0};
    std::unique_ptr<WebContext> web_;
    std::shared_ptr<SimulationPort> sim_port_;
    ConnectionLimit clients_open_;
    PeerLimit clients_without_token_;  // HTTP connections without the token: all but the reserve, a share per address
    RateLimiter introductions_;        // new simulation-port connections per address
    RateLimiter info_replies_;         // UDP replies per address
    TokenBucket info_total_;           // and to everybody (on the listeners' strand)
    LogLimiter log_;                   // the listeners' own lines
    std::vector<std::thread> threads_;
    bool stopped_ = false;
};

// A random token for steering: 128 bits, hex (net::make_secret).
std::string make_token();

}  // namespace iris::server
