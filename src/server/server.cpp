#include "server/server.h"

#include <boost/asio/ip/host_name.hpp>
#include <boost/asio/strand.hpp>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>

#include "core/error.h"
#include "net/framing.h"
#include "net/payloads.h"
#include "server/sessions.h"
#include "server/simulation.h"

namespace iris::server {

namespace asio = boost::asio;
using udp = asio::ip::udp;

namespace {
tcp::acceptor listen_on(asio::io_context& io, const std::string& address, uint16_t& port, const char* what) {
    boost::system::error_code ec;
    auto ip = asio::ip::make_address(address, ec);
    if (ec) throw Error("--bind " + address + ": not an IP address");
    tcp::acceptor acceptor(io);
    tcp::endpoint endpoint(ip, port);
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) acceptor.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) acceptor.bind(endpoint, ec);
    if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) throw Error(std::string(what) + " " + address + ":" + std::to_string(port) + ": " + ec.message());
    port = acceptor.local_endpoint().port();
    return acceptor;
}
}  // namespace

std::string make_token() {
    std::random_device random;
    std::string token;
    static const char* hex = "0123456789abcdef";
    for (int i = 0; i < 32; ++i) token.push_back(hex[random() & 15]);
    return token;
}

Server::Server(Settings settings)
    : settings_(std::move(settings)),
      sim_acceptor_(listen_on(io_, settings_.bind, settings_.sim_port, "--sim-port")),
      http_acceptor_(listen_on(io_, settings_.bind, settings_.http_port, "--http-port")),
      info_socket_(io_),
      listen_strand_(asio::make_strand(io_)),
      simulations_open_(settings_.max_simulations),
      clients_open_(settings_.max_clients) {
    if (settings_.info_port >= 0) {
        boost::system::error_code ec;
        udp::endpoint endpoint(asio::ip::make_address(settings_.bind), uint16_t(settings_.info_port));
        info_socket_.open(endpoint.protocol(), ec);
        if (!ec) info_socket_.bind(endpoint, ec);
        if (ec) throw Error("--infoport " + std::to_string(settings_.info_port) + ": " + ec.message());
        settings_.info_port = info_socket_.local_endpoint().port();
    }
    if (settings_.uri_host.empty()) {
        auto ip = asio::ip::make_address(settings_.bind);
        settings_.uri_host = ip.is_unspecified() ? asio::ip::host_name() : (ip.is_v6() ? "[" + settings_.bind + "]" : settings_.bind);
    }
    web_ = std::make_unique<WebContext>(registry_, settings_);
}

Server::~Server() { stop(); }

void Server::start() {
    accept_simulations();
    accept_http();
    if (info_socket_.is_open()) receive_info();
    for (int i = 0; i < std::max(1, settings_.io_threads); ++i) threads_.emplace_back([this] { io_.run(); });
}

void Server::accept_simulations() {
    sim_acceptor_.async_accept(asio::make_strand(io_), asio::bind_executor(listen_strand_, [this](boost::system::error_code ec, tcp::socket socket) {
        if (!sim_acceptor_.is_open()) return;
        if (!ec) {
            if (auto slot = simulations_open_.take())
                std::make_shared<Simulation>(std::move(socket), registry_, settings_, std::move(slot))->start();
            else
                std::fputs("iris-server: refused a simulation connection: too many open\n", stderr);  // socket closes here
        }
        accept_simulations();
    }));
}

void Server::accept_http() {
    http_acceptor_.async_accept(asio::make_strand(io_), asio::bind_executor(listen_strand_, [this](boost::system::error_code ec, tcp::socket socket) {
        if (!http_acceptor_.is_open()) return;
        if (!ec) {
            // Frames and acknowledgements are latency-bound; Nagle would hold small writes back.
            boost::system::error_code option_error;
            socket.set_option(tcp::no_delay(true), option_error);
            if (auto slot = clients_open_.take()) std::make_shared<HttpSession>(std::move(socket), *web_, std::move(slot))->run();
        }
        accept_http();
    }));
}

void Server::receive_info() {
    info_socket_.async_receive_from(asio::buffer(info_buffer_), info_peer_, asio::bind_executor(listen_strand_, [this](boost::system::error_code ec, size_t n) {
        if (!info_socket_.is_open()) return;
        uint8_t query[8] = {uint8_t(net::MessageId::ListVisualizations), 0, 0, 0, 0, 0, 0, 0};
        if (!ec && n >= 8 && std::memcmp(info_buffer_.data(), query, 8) == 0) {
            std::vector<SimulationSummary> list = registry_.list();
            std::erase_if(list, [](const SimulationSummary& s) { return s.state == "finished" || s.state == "lost"; });
            std::vector<uint8_t> reply;
            std::vector<std::string> uris;
            for (const auto& s : list)
                uris.push_back("ws://" + settings_.uri_host + ":" + std::to_string(settings_.http_port) + "/ws?sim=" + s.name);
            // One datagram: keep it under the usual 64 KiB limit.
            size_t total = 16;
            size_t count = 0;
            while (count < uris.size() && total + 8 + uris[count].size() < 60000) total += 8 + uris[count++].size();
            net::Message length = net::make_count(uint32_t(count));
            net::append_frame(reply, length.id, length.payload);
            for (size_t i = 0; i < count; ++i) net::append_frame(reply, net::MessageId::VisRivURI, net::make_text(net::MessageId::VisRivURI, uris[i]).payload);
            boost::system::error_code send_error;
            info_socket_.send_to(asio::buffer(reply), info_peer_, 0, send_error);  // UDP: never blocks for long
        }
        receive_info();
    }));
}

void Server::stop() {
    if (stopped_) return;
    stopped_ = true;
    // On the listeners' strand: their handlers may be running on another thread right now.
    asio::post(listen_strand_, [this] {
        boost::system::error_code ec;
        sim_acceptor_.close(ec);
        http_acceptor_.close(ec);
        info_socket_.close(ec);
    });
    for (auto& simulation : registry_.connected()) simulation->stop();
    for (auto& viewer : web_->live()) viewer->close();
    if (!threads_.empty()) {
        // Give the goodbyes a moment to go out; nothing waits on a peer that does not read.
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    io_.stop();
    for (auto& t : threads_) t.join();
    threads_.clear();
}

}  // namespace iris::server
