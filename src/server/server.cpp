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
#include "net/secret.h"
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

std::string make_token() { return net::make_secret(); }

namespace {
Settings prepared(Settings s, std::string& clamped, long& descriptors) {
    if (s.sim_secret.empty()) s.sim_secret = net::make_secret();
    clamped = clamp_to_descriptors(s, &descriptors);
    if (s.reserved_clients < 0) s.reserved_clients = s.max_clients / 8;
    s.reserved_clients = std::min(s.reserved_clients, s.max_clients - 1);
    return s;
}

bool out_of_resources(const boost::system::error_code& ec) {
    return ec == asio::error::no_descriptors || ec == boost::system::errc::too_many_files_open_in_system ||
           ec == asio::error::no_buffer_space || ec == asio::error::no_memory;
}

std::string peer_of(const tcp::socket& socket) {
    boost::system::error_code ec;
    auto remote = socket.remote_endpoint(ec);
    return ec ? std::string("?") : peer_key(remote.address());
}
}  // namespace

Server::Server(Settings settings)
    : settings_(prepared(std::move(settings), clamped_, descriptors_)),
      sim_acceptor_(listen_on(io_, settings_.bind, settings_.sim_port, "--sim-port")),
      http_acceptor_(listen_on(io_, settings_.bind, settings_.http_port, "--http-port")),
      info_socket_(io_),
      listen_strand_(asio::make_strand(io_)),
      sim_backoff_(listen_strand_),
      http_backoff_(listen_strand_),
      clients_open_(settings_.max_clients),
      clients_without_token_(settings_.max_clients - settings_.reserved_clients, settings_.clients_per_peer),
      introductions_(settings_.introductions_per_s, settings_.introduction_burst),
      info_replies_(settings_.info_replies_per_s, settings_.info_reply_burst),
      info_total_(settings_.info_replies_total_per_s, settings_.info_replies_total_per_s),
      log_(settings_.log_lines_per_s, settings_.log_burst) {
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
    sim_port_ = std::make_shared<SimulationPort>(settings_);
}

Server::~Server() { stop(); }

void Server::start() {
    accept_simulations();
    accept_http();
    if (info_socket_.is_open()) receive_info();
    for (int i = 0; i < std::max(1, settings_.io_threads); ++i) threads_.emplace_back([this] { io_.run(); });
}

bool Server::back_off(const boost::system::error_code& ec, asio::steady_timer& timer, std::chrono::milliseconds& wait,
                      void (Server::*again)(), const char* port) {
    if (!out_of_resources(ec)) {
        wait = std::chrono::milliseconds(0);
        return false;
    }
    wait = std::clamp(wait * 2, std::chrono::milliseconds(10), std::chrono::milliseconds(1000));
    log_.line(std::string("iris-server: ") + port + ": cannot accept (" + ec.message() + "); accepting again in " +
              std::to_string(wait.count()) + " ms");
    timer.expires_after(wait);
    timer.async_wait([this, again](boost::system::error_code timer_error) {
        if (!timer_error) (this->*again)();
    });
    return true;
}

void Server::accept_simulations() {
    sim_acceptor_.async_accept(asio::make_strand(io_), asio::bind_executor(listen_strand_, [this](boost::system::error_code ec, tcp::socket socket) {
        if (!sim_acceptor_.is_open()) return;
        if (back_off(ec, sim_backoff_, sim_wait_, &Server::accept_simulations, "--sim-port")) return;
        if (!ec) {
            const std::string peer = peer_of(socket);
            if (!introductions_.allow(peer)) {
                log_.line("iris-server: refused a simulation connection from " + peer + ": too many new connections from it");
            } else {
                // Until it authenticates, a connection is on probation: the oldest of them (of its
                // address first) is let go when more come, so that waiting holds no place.
                auto simulation = std::make_shared<Simulation>(std::move(socket), registry_, settings_, sim_port_);
                if (auto evicted = sim_port_->probation.admit(peer, simulation)) evicted->evict();
                simulation->start();
            }
        }  // a refused socket closes here
        accept_simulations();
    }));
}

void Server::accept_http() {
    http_acceptor_.async_accept(asio::make_strand(io_), asio::bind_executor(listen_strand_, [this](boost::system::error_code ec, tcp::socket socket) {
        if (!http_acceptor_.is_open()) return;
        if (back_off(ec, http_backoff_, http_wait_, &Server::accept_http, "--http-port")) return;
        if (!ec) {
            // Frames and acknowledgements are latency-bound; Nagle would hold small writes back.
            boost::system::error_code option_error;
            socket.set_option(tcp::no_delay(true), option_error);
            if (auto slot = clients_open_.take()) {
                const std::string peer = peer_of(socket);
                if (auto peer_slot = clients_without_token_.take(peer)) {
                    std::make_shared<HttpSession>(std::move(socket), *web_, std::move(slot), std::move(peer_slot))->run();
                } else {
                    // Over its address's share, or into the reserve: it may still show the token at once.
                    auto session = std::make_shared<HttpSession>(std::move(socket), *web_, std::move(slot), nullptr);
                    if (auto evicted = web_->probation.admit("", session)) evicted->evict();
                    session->run();
                }
            } else {
                log_.line("iris-server: --http-port: refused a connection: " + std::to_string(clients_open_.max()) + " are open");
            }
        }
        accept_http();
    }));
}

void Server::receive_info() {
    info_socket_.async_receive_from(asio::buffer(info_buffer_), info_peer_, asio::bind_executor(listen_strand_, [this](boost::system::error_code ec, size_t n) {
        if (!info_socket_.is_open()) return;
        uint8_t query[8] = {uint8_t(net::MessageId::ListVisualizations), 0, 0, 0, 0, 0, 0, 0};
        // The exact query only, and replies rate-limited per address and in all: a reply is larger
        // than the query, and UDP's sender address can be forged (a reflection attack).
        if (!ec && n == 8 && std::memcmp(info_buffer_.data(), query, 8) == 0 && info_replies_.allow(peer_key(info_peer_.address())) &&
            info_total_.take()) {
            std::vector<SimulationSummary> list = registry_.list();
            std::erase_if(list, [](const SimulationSummary& s) { return s.state == "finished" || s.state == "lost"; });
            std::vector<uint8_t> reply;
            std::vector<std::string> uris;
            for (const auto& s : list)
                uris.push_back("ws://" + settings_.uri_host + ":" + std::to_string(settings_.http_port) + "/ws?sim=" + s.name);
            // One datagram of at most info_reply_bytes: the URIs that fit.
            size_t total = 12;
            size_t count = 0;
            while (count < uris.size() && total + 8 + uris[count].size() <= settings_.info_reply_bytes) total += 8 + uris[count++].size();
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
