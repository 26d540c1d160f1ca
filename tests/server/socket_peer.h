// A plain blocking TCP peer for tests: listens or connects on loopback and speaks the framed
// protocol through the real src/net encoder and decoder, or sends raw (malformed) bytes.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "net/framing.h"
#include "patience.h"
#include "net/payloads.h"

namespace iris::test {

class Listener {
public:
    explicit Listener(uint16_t port = 0) {
        fd_ = socket(AF_INET, SOCK_STREAM, 0);
        int one = 1;
        setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(port);
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(fd_, 8) != 0)
            throw std::runtime_error("Listener: cannot listen");
        socklen_t len = sizeof a;
        getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
        port_ = ntohs(a.sin_port);
    }
    ~Listener() { ::close(fd_); }
    uint16_t port() const { return port_; }
    // A connected socket, or -1 after `timeout`.
    int accept_one(std::chrono::milliseconds timeout = kPatience) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, int(timeout.count())) <= 0) return -1;
        return ::accept(fd_, nullptr, nullptr);
    }

private:
    int fd_ = -1;
    uint16_t port_ = 0;
};

class Peer {
public:
    explicit Peer(int fd) : fd_(fd) {}
    // From `source` (any of 127.0.0.0/8: on loopback every such address is this host, so that a
    // test can be many peers), to 127.0.0.1:port. Throws when the connection is refused.
    static Peer connect_to(uint16_t port, const char* source = nullptr) {
        int fd = socket(AF_INET, SOCK_STREAM, 0);
        if (source) {
            sockaddr_in from{};
            from.sin_family = AF_INET;
            inet_pton(AF_INET, source, &from.sin_addr);
            if (bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0) {
                ::close(fd);
                throw std::runtime_error("Peer: cannot bind to the source address");
            }
        }
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(port);
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
            ::close(fd);
            throw std::runtime_error("Peer: cannot connect");
        }
        int one = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        return Peer(fd);
    }
    Peer(Peer&& o) noexcept : fd_(o.fd_), closed_(o.closed_), head_(std::move(o.head_)), decoder_(std::move(o.decoder_)) { o.fd_ = -1; }
    ~Peer() { close(); }
    void close() {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }
    bool valid() const { return fd_ >= 0; }
    int fd() const { return fd_; }

    bool send_bytes(const std::vector<uint8_t>& bytes) {
        size_t at = 0;
        while (at < bytes.size()) {
            ssize_t n = ::send(fd_, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
            if (n <= 0) return false;
            at += size_t(n);
        }
        return true;
    }
    bool send(const net::Message& m) { return send_bytes(net::encode_frame(m)); }
    // As send_bytes, but false once the other side has taken no byte for `patience`: a peer that
    // stopped reading for good never takes one again, so this tells "blocked" from "slow" by
    // progress rather than by how long the whole write took.
    bool send_bytes_progressing(const std::vector<uint8_t>& bytes, std::chrono::milliseconds patience = kPatience) {
        size_t at = 0;
        while (at < bytes.size()) {
            pollfd p{fd_, POLLOUT, 0};
            if (::poll(&p, 1, int(patience.count())) <= 0) return false;
            ssize_t n = ::send(fd_, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL | MSG_DONTWAIT);
            if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) continue;
            if (n <= 0) return false;
            at += size_t(n);
        }
        return true;
    }
    // A simulation's introduction as the plugin's link begins it: Authenticate, then VisName.
    bool introduce(const std::string& name, const std::string& secret = "sim-secret", uint64_t run = 1) {
        return send(net::make_authenticate({run, secret})) && send(net::make_text(net::MessageId::VisName, name));
    }

    // The next whole message, or nothing when the peer closed or `timeout` passed.
    std::optional<net::Message> receive(std::chrono::milliseconds timeout = kPatience) {
        auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            net::FrameDecoder::Result r = decoder_.next();
            if (r.status == net::FrameDecoder::Status::message) return r.message;
            if (r.status != net::FrameDecoder::Status::need_more) return std::nullopt;
            auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
            if (left.count() <= 0) return std::nullopt;
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, int(left.count())) <= 0) return std::nullopt;
            uint8_t buffer[65536];
            ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
            if (n <= 0) {
                closed_ = true;
                return std::nullopt;
            }
            decoder_.feed(buffer, size_t(n));
        }
    }
    // The next message with this id, skipping others.
    std::optional<net::Message> receive(net::MessageId id, std::chrono::milliseconds timeout = kPatience) {
        auto deadline = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < deadline) {
            auto m = receive(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
            if (!m) return std::nullopt;
            if (m->id == id) return m;
        }
        return std::nullopt;
    }
    // Text sent as is (an HTTP request); then the first line of the answer, "" when none came.
    std::string ask(const std::string& text, std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
        if (!text.empty() && !send_bytes(std::vector<uint8_t>(text.begin(), text.end()))) return "";
        std::string got;
        auto deadline = std::chrono::steady_clock::now() + timeout;
        while (got.find("\r\n\r\n") == std::string::npos) {
            auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
            pollfd p{fd_, POLLIN, 0};
            if (left.count() <= 0 || ::poll(&p, 1, int(left.count())) <= 0) break;
            char buffer[4096];
            ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
            if (n <= 0) break;
            got.append(buffer, size_t(n));
            head_ = got;
        }
        return got.substr(0, got.find("\r\n"));
    }
    // What ask() read: the answer's first bytes (its headers, usually).
    const std::string& head() const { return head_; }
    // Whether the other side closed the connection (reads until EOF or timeout).
    bool closed_by_peer(std::chrono::milliseconds timeout = kPatience) {
        auto deadline = std::chrono::steady_clock::now() + timeout;
        while (!closed_ && std::chrono::steady_clock::now() < deadline) {
            if (!receive(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now())) && !closed_)
                return false;
        }
        return closed_;
    }

private:
    int fd_ = -1;
    bool closed_ = false;
    std::string head_;
    net::FrameDecoder decoder_;
};

}  // namespace iris::test
