#include "net/sim_link.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "net/framing.h"
#include "net/payloads.h"

namespace iris::net {

namespace {

constexpr size_t kReadChunk = 1 << 16;
constexpr int kConnectTimeoutMs = 3000;

void set_nonblocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL, 0) | O_NONBLOCK); }

void drain(int fd) {
    uint8_t buffer[256];
    while (read(fd, buffer, sizeof buffer) > 0) {
    }
}

std::string system_error(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

SimLink::SimLink(Options options, Introduction introduction)
    : options_(std::move(options)), introduction_(std::move(introduction)) {
    std::random_device random;
    run_ = uint64_t(random()) << 32 | random();
    backoff_ = options_.retry_min;
    if (pipe(wake_pipe_) != 0) throw Error(system_error("SimLink: pipe"));
    set_nonblocking(wake_pipe_[0]);
    set_nonblocking(wake_pipe_[1]);
    thread_ = std::thread([this] { loop(); });
}

void SimLink::log(const std::string& line) {
    if (options_.log) return options_.log(line);
    std::string text = "iris link: " + line + "\n";
    std::fputs(text.c_str(), stderr);
}

SimLink::~SimLink() {
    close(std::chrono::milliseconds(200));
    ::close(wake_pipe_[0]);
    ::close(wake_pipe_[1]);
}

void SimLink::wake() {
    uint8_t byte = 1;
    [[maybe_unused]] ssize_t n = write(wake_pipe_[1], &byte, 1);  // a full pipe already wakes the thread
}

void SimLink::set_error(const std::string& why) {
    std::lock_guard lock(mutex_);
    last_error_ = why;
}

std::string SimLink::last_error() const {
    std::lock_guard lock(mutex_);
    return last_error_;
}

void SimLink::queue_locked(Message message, bool frame) {
    if ((!connected_.load() && !introducing_) || closing_) {
        (frame ? frames_dropped_ : messages_dropped_)++;
        return;
    }
    std::deque<Outgoing>& queue = frame ? frames_ : messages_;
    size_t limit = frame ? options_.frame_queue : options_.message_queue;
    while (!queue.empty() && queue.size() >= limit) {
        queue.pop_front();  // the oldest waiting one is the least worth sending
        (frame ? frames_dropped_ : messages_dropped_)++;
    }
    if (limit == 0) {
        (frame ? frames_dropped_ : messages_dropped_)++;
        return;
    }
    Outgoing out;
    uint32_t id = uint32_t(message.id), length = uint32_t(message.payload.size());
    std::memcpy(out.header, &id, 4);
    std::memcpy(out.header + 4, &length, 4);
    out.message = std::move(message);
    out.frame = frame;
    queue.push_back(std::move(out));
}

void SimLink::send(Message message) {
    if (message.id == MessageId::Image) return send_frame(std::move(message));
    if (message.payload.size() > payload_limit(uint32_t(message.id))) {
        messages_dropped_++;
        set_error(message_name(message.id) + ": payload over the size limit, not sent");
        return;
    }
    {
        std::lock_guard lock(mutex_);
        queue_locked(std::move(message), false);
    }
    wake();
}

void SimLink::send_frame(Message image) {
    if (image.payload.size() > kMaxImagePayload) {
        frames_dropped_++;
        set_error("Image: payload over the size limit, not sent");
        return;
    }
    image.id = MessageId::Image;
    {
        std::lock_guard lock(mutex_);
        queue_locked(std::move(image), true);
    }
    wake();
}

std::vector<SimLink::Received> SimLink::poll() {
    std::deque<Inbound> taken;
    std::vector<Received> out;
    {
        std::lock_guard lock(mutex_);
        taken.swap(inbox_);
        inbox_bytes_ = 0;
        for (Inbound& in : taken) {
            if (in.connection == connection_) applied_ = in.seq;
            if (in.valid) out.push_back({std::move(in.message), in.seq});
        }
    }
    wake();  // reading may have paused on a full inbox
    return out;
}

uint64_t SimLink::applied() const {
    std::lock_guard lock(mutex_);
    return applied_;
}

void SimLink::close(std::chrono::milliseconds linger) {
    {
        std::lock_guard lock(mutex_);
        if (!closing_) {
            if (connected_.load()) queue_locked(make_empty(MessageId::CloseConnection), false);
            closing_ = true;
            close_deadline_ = std::chrono::steady_clock::now() + linger;
        }
    }
    wake();
    if (thread_.joinable()) thread_.join();
}

bool SimLink::connect_once() {
    attempts_++;
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    std::string port = std::to_string(options_.port);
    if (int rc = getaddrinfo(options_.host.c_str(), port.c_str(), &hints, &found); rc != 0) {
        set_error("resolve " + options_.host + ": " + gai_strerror(rc));
        return false;
    }
    int fd = -1;
    std::string error = "connect " + options_.host + ":" + port + ": no address";
    for (addrinfo* a = found; a && fd < 0; a = a->ai_next) {
        fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) continue;
        set_nonblocking(fd);
        int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
        if (rc != 0 && errno == EINPROGRESS) {
            pollfd fds[2] = {{fd, POLLOUT, 0}, {wake_pipe_[0], POLLIN, 0}};
            auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kConnectTimeoutMs);
            rc = -1;
            errno = ETIMEDOUT;
            while (std::chrono::steady_clock::now() < deadline) {
                int left = int(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
                if (::poll(fds, 2, left < 1 ? 1 : left) < 0 && errno != EINTR) break;
                if (fds[1].revents) {
                    drain(wake_pipe_[0]);
                    std::lock_guard lock(mutex_);
                    if (closing_) {
                        errno = ECANCELED;
                        break;
                    }
                }
                if (fds[0].revents) {
                    int so_error = 0;
                    socklen_t len = sizeof so_error;
                    getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len);
                    errno = so_error;
                    rc = so_error == 0 ? 0 : -1;
                    break;
                }
            }
        }
        if (rc != 0) {
            error = system_error(("connect " + options_.host + ":" + port).c_str());
            ::close(fd);
            fd = -1;
        }
    }
    freeaddrinfo(found);
    if (fd < 0) {
        set_error(error);
        return false;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    socket_ = fd;
    received_seq_ = 0;
    accepted_ = false;
    refusal_.clear();
    decoder_ = FrameDecoder();
    decoder_.set_limit(kMaxPayload);  // the server sends no images
    // Messages sent while the introduction is being gathered are kept and go out after it: the
    // caller sends after every change, so the last of them is never older than the snapshot.
    // The callback runs without the link's lock, so it may take the caller's locks.
    {
        std::lock_guard lock(mutex_);
        introducing_ = true;
    }
    std::vector<Message> intro;
    try {
        if (introduction_) intro = introduction_();
    } catch (const std::exception& e) {
        set_error(std::string("introduction: ") + e.what());
    }
    std::lock_guard lock(mutex_);
    introducing_ = false;
    ++connection_;
    applied_ = 0;
    connected_ = true;
    connections_++;
    std::deque<Outgoing> held;
    held.swap(messages_);
    if (!options_.secret.empty()) queue_locked(make_authenticate({run_, options_.secret}), false);
    for (Message& m : intro) queue_locked(std::move(m), m.id == MessageId::Image);
    for (Outgoing& o : held) messages_.push_back(std::move(o));
    return true;
}

void SimLink::disconnect(const std::string& why) {
    if (socket_ >= 0) ::close(socket_);
    socket_ = -1;
    retry_pending_ = true;
    std::string said = why;
    bool closing;
    {
        std::lock_guard lock(mutex_);
        closing = closing_;
    }
    if (accepted_) {
        backoff_ = options_.retry_min;  // it worked: a lost connection is retried soon
    } else {
        refusals_++;
        std::string reason = refusal_.empty() ? why : "the server refused this simulation: " + refusal_;
        said = reason;
        auto now = std::chrono::steady_clock::now();
        if (!closing && (reason != logged_refusal_ || now - logged_at_ > std::chrono::minutes(1))) {
            log(reason + " (retrying, at most every " + std::to_string(options_.retry_max.count()) + " ms)");
            logged_refusal_ = reason;
            logged_at_ = now;
        }
    }
    accepted_ = false;
    std::lock_guard lock(mutex_);
    connected_ = false;
    frames_dropped_ += frames_.size() + (have_current_ && current_.frame ? 1 : 0);
    messages_dropped_ += messages_.size() + (have_current_ && !current_.frame ? 1 : 0);
    frames_.clear();
    messages_.clear();
    have_current_ = false;
    if (!closing_) last_error_ = said;
}

bool SimLink::read_some() {
    uint8_t buffer[kReadChunk];
    for (int round = 0; round < 16; ++round) {
        ssize_t n = recv(socket_, buffer, sizeof buffer, MSG_DONTWAIT);
        if (n == 0) {
            disconnect("the server closed the connection");
            return false;
        }
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
            disconnect(system_error("receive"));
            return false;
        }
        decoder_.feed(buffer, size_t(n));
        for (;;) {
            FrameDecoder::Result r = decoder_.next();
            if (r.status == FrameDecoder::Status::need_more) break;
            if (r.status == FrameDecoder::Status::fatal) {
                std::vector<uint8_t> reply = encode_frame(make_error(r.error));
                [[maybe_unused]] ssize_t sent = ::send(socket_, reply.data(), reply.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
                disconnect("from the server: " + r.error);
                return false;
            }
            Inbound in;
            in.seq = ++received_seq_;
            bool closing_message = false;
            std::string problem = r.error;
            if (r.status == FrameDecoder::Status::message) {
                try {
                    validate(r.message, Sender::server);
                    in.valid = true;
                } catch (const ProtocolError& e) {
                    problem = e.what();
                }
                closing_message = in.valid && r.message.id == MessageId::CloseConnection;
                if (in.valid && r.message.id == MessageId::Error && !accepted_)
                    refusal_ = one_line(std::string(r.message.payload.begin(), r.message.payload.end()));
                else if (in.valid && !closing_message)
                    accepted_ = true;
                in.message = std::move(r.message);
            }
            {
                std::lock_guard lock(mutex_);
                in.connection = connection_;
                // Never answer an Error with an Error: two broken peers would echo forever.
                if (!in.valid && in.message.id != MessageId::Error) queue_locked(make_error(problem), false);
                if (!in.valid) last_error_ = "from the server: " + problem;
                inbox_bytes_ += in.message.payload.size();
                inbox_.push_back(std::move(in));
            }
            if (closing_message) {
                disconnect("the server closed the connection");
                return false;
            }
        }
        std::lock_guard lock(mutex_);
        if (inbox_full_locked()) return true;
    }
    return true;
}

bool SimLink::write_some() {
    for (int round = 0; round < 64; ++round) {
        if (!have_current_) {
            std::lock_guard lock(mutex_);
            std::deque<Outgoing>& queue = !messages_.empty() ? messages_ : frames_;
            if (queue.empty()) return true;
            current_ = std::move(queue.front());
            queue.pop_front();
            have_current_ = true;
        }
        size_t total = 8 + current_.message.payload.size();
        iovec parts[2];
        int count = 0;
        if (current_.offset < 8) parts[count++] = {current_.header + current_.offset, 8 - current_.offset};
        size_t payload_offset = current_.offset < 8 ? 0 : current_.offset - 8;
        if (payload_offset < current_.message.payload.size())
            parts[count++] = {current_.message.payload.data() + payload_offset, current_.message.payload.size() - payload_offset};
        msghdr header{};
        header.msg_iov = parts;
        header.msg_iovlen = size_t(count);
        ssize_t n = count ? sendmsg(socket_, &header, MSG_DONTWAIT | MSG_NOSIGNAL) : 0;
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
            disconnect(system_error("send"));
            return false;
        }
        current_.offset += size_t(n);
        if (current_.offset < total) return true;
        if (current_.frame) frames_sent_++;
        have_current_ = false;
    }
    return true;
}

// Waits out the back-off (its upper half, at random), whatever is sent meanwhile; only close() cuts it short.
void SimLink::wait_to_retry() {
    static thread_local std::minstd_rand jitter(std::random_device{}());
    const int64_t full = std::max<int64_t>(1, backoff_.count());
    const int64_t wait = full / 2 + int64_t(jitter() % uint64_t(full - full / 2 + 1));
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait);
    for (;;) {
        {
            std::lock_guard lock(mutex_);
            if (closing_) break;
        }
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now()).count();
        if (left <= 0) break;
        pollfd wake{wake_pipe_[0], POLLIN, 0};
        ::poll(&wake, 1, int(left));
        drain(wake_pipe_[0]);
    }
    backoff_ = std::min(backoff_ * 2, options_.retry_max);
    retry_pending_ = false;
}

void SimLink::loop() {
    for (;;) {
        bool closing, inbox_full, have_output;
        std::chrono::steady_clock::time_point deadline;
        {
            std::lock_guard lock(mutex_);
            closing = closing_;
            deadline = close_deadline_;
            inbox_full = inbox_full_locked();
            have_output = have_current_ || !messages_.empty() || !frames_.empty();
        }
        if (closing && (socket_ < 0 || !have_output || std::chrono::steady_clock::now() >= deadline)) break;
        if (socket_ < 0) {
            if (retry_pending_) {
                wait_to_retry();
                continue;
            }
            if (!connect_once()) retry_pending_ = true;
            continue;
        }
        pollfd fds[2] = {{socket_, short((inbox_full ? 0 : POLLIN) | (have_output ? POLLOUT : 0)), 0},
                         {wake_pipe_[0], POLLIN, 0}};
        int timeout = 1000;
        if (closing)
            timeout = int(std::max<int64_t>(1, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count()));
        if (::poll(fds, 2, timeout) < 0 && errno != EINTR) {
            disconnect(system_error("poll"));
            continue;
        }
        if (fds[1].revents) drain(wake_pipe_[0]);
        if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
            if (fds[0].revents & POLLIN || !(fds[0].revents & POLLOUT)) {
                if (!read_some()) continue;
            }
        }
        if (fds[0].revents & (POLLOUT | POLLERR)) write_some();
    }
    if (socket_ >= 0) {
        shutdown(socket_, SHUT_WR);
        ::close(socket_);
        socket_ = -1;
    }
    connected_ = false;
}

}  // namespace iris::net
