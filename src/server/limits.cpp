#include "server/limits.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>

namespace iris::server {

std::string peer_key(const boost::asio::ip::address& address) {
    if (address.is_v4()) return address.to_string();
    auto v6 = address.to_v6();
    if (v6.is_v4_mapped()) return boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, v6).to_string();
    auto bytes = v6.to_bytes();
    std::fill(bytes.begin() + 8, bytes.end(), 0);
    return boost::asio::ip::address_v6(bytes).to_string() + "/64";
}

void TokenBucket::refill(Clock::time_point now) {
    double seconds = std::chrono::duration<double>(now - last_).count();
    if (seconds > 0) {
        tokens_ = std::min(burst_, tokens_ + seconds * rate_);
        last_ = now;
    }
}

bool TokenBucket::take(Clock::time_point now) {
    refill(now);
    if (tokens_ < 1) return false;
    tokens_ -= 1;
    return true;
}

int64_t TokenBucket::wait_ms(Clock::time_point now) {
    refill(now);
    if (tokens_ >= 1 || rate_ <= 0) return 0;
    return int64_t((1 - tokens_) / rate_ * 1000) + 1;
}

bool TokenBucket::full(Clock::time_point now) {
    refill(now);
    return tokens_ >= burst_;
}

bool RateLimiter::allow(const std::string& key) {
    std::lock_guard lock(mutex_);
    auto now = Clock::now();
    auto it = buckets_.find(key);
    if (it == buckets_.end()) {
        if (buckets_.size() >= max_keys_) {
            // Buckets that have filled up again say nothing a new one would not: drop them.
            for (auto b = buckets_.begin(); b != buckets_.end();) b = b->second.full(now) ? buckets_.erase(b) : std::next(b);
        }
        if (buckets_.size() >= max_keys_) return overflow_.take(now);
        it = buckets_.emplace(key, TokenBucket(rate_, burst_)).first;
    }
    return it->second.take(now);
}

PeerLimit::PeerLimit(int total, int per_peer) {
    state_->total = total;
    state_->per_peer = per_peer;
}

std::shared_ptr<void> PeerLimit::take(const std::string& key) {
    std::lock_guard lock(state_->mutex);
    int& held = state_->held[key];
    if (state_->open >= state_->total || held >= state_->per_peer) {
        if (held == 0) state_->held.erase(key);
        return nullptr;
    }
    ++held;
    ++state_->open;
    auto state = state_;
    return std::shared_ptr<void>(new char, [state, key](void* p) {
        delete static_cast<char*>(p);
        std::lock_guard lock(state->mutex);
        --state->open;
        if (--state->held[key] <= 0) state->held.erase(key);
    });
}

int PeerLimit::open() const {
    std::lock_guard lock(state_->mutex);
    return state_->open;
}

int PeerLimit::open(const std::string& key) const {
    std::lock_guard lock(state_->mutex);
    auto it = state_->held.find(key);
    return it == state_->held.end() ? 0 : it->second;
}

void LogLimiter::line(const std::string& text) {
    std::string out;
    {
        std::lock_guard lock(mutex_);
        if (!bucket_.take()) {
            ++left_out_;
            return;
        }
        out = text;
        if (left_out_) out += " (" + std::to_string(left_out_) + " more lines like it left out)";
        left_out_ = 0;
    }
    out += "\n";
    std::fputs(out.c_str(), stderr);
}

std::string clamp_to_descriptors(Settings& s, long* descriptors) {
    rlimit limit{};
    if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return "";
    if (limit.rlim_cur != RLIM_INFINITY && (limit.rlim_max == RLIM_INFINITY || limit.rlim_cur < limit.rlim_max)) {
        rlimit raised = limit;
        raised.rlim_cur = limit.rlim_max == RLIM_INFINITY ? std::max<rlim_t>(limit.rlim_cur, 1 << 20) : limit.rlim_max;
        if (setrlimit(RLIMIT_NOFILE, &raised) == 0) limit = raised;
    }
    long files = limit.rlim_cur == RLIM_INFINITY ? (1L << 30) : long(limit.rlim_cur);
    if (descriptors) *descriptors = files;
    // Every place the limits admit holds one descriptor; a connection over a limit holds one for a moment.
    const long wanted = long(s.max_simulations) + s.max_unauthenticated + s.max_clients + s.probation;
    const long room = files - kSpareDescriptors;
    if (wanted <= room) return "";
    const int before_sims = s.max_simulations, before_clients = s.max_clients;
    const double scale = room > 16 ? double(room) / double(wanted) : 0.0;
    auto scaled = [&](int v, int least) { return std::max(least, int(double(v) * scale)); };
    s.max_simulations = scaled(s.max_simulations, 1);
    s.max_unauthenticated = scaled(s.max_unauthenticated, 1);
    s.max_clients = scaled(s.max_clients, 2);
    s.probation = scaled(s.probation, 1);
    s.unauthenticated_per_peer = std::min(s.unauthenticated_per_peer, s.max_unauthenticated);
    s.clients_per_peer = std::min(s.clients_per_peer, s.max_clients);
    if (s.reserved_clients > s.max_clients / 2) s.reserved_clients = s.max_clients / 2;
    return "connection limits clamped to the descriptor limit of " + std::to_string(files) + " (RLIMIT_NOFILE): " +
           std::to_string(s.max_simulations) + " simulations (was " + std::to_string(before_sims) + "), " +
           std::to_string(s.max_clients) + " HTTP connections (was " + std::to_string(before_clients) + ")";
}

}  // namespace iris::server
