// iris-server: the simulation port (framed TCP), the HTTP port (list, web client, WebSocket), and
// the optional UDP list. Bound at construction (port 0 picks a free one); served by a pool of
// threads in the background until stop().
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/strand.hpp>

#include <array>
#include <memory>
#include <thread>
#include <vector>

#include "server/registry.h"
#include "server/settings.h"

namespace iris::server {

struct WebContext;

class Server {
public:
    // Binds every port; throws iris::Error naming the port that cannot be bound.
    explicit Server(Settings settings);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    uint16_t sim_port() const { return settings_.sim_port; }
    uint16_t http_port() const { return settings_.http_port; }
    int info_port() const { return settings_.info_port; }
    const Settings& settings() const { return settings_; }
    Registry& registry() { return registry_; }

    void start();
    // Tells every simulation (CloseConnection) and viewer (WebSocket close), waits briefly for
    // that to go out, and stops the threads. Safe to call more than once.
    void stop();

private:
    void accept_simulations();
    void accept_http();
    void receive_info();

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
    std::unique_ptr<WebContext> web_;
    ConnectionLimit simulations_open_, clients_open_;
    std::vector<std::thread> threads_;
    bool stopped_ = false;
};

// A random token for steering: 128 bits, hex.
std::string make_token();

}  // namespace iris::server
