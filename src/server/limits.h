// What one peer may hold and how fast it may ask: token buckets, counts per address with a
// ceiling, the oldest-first letting go of connections that have not proven anything yet, a log that
// one peer cannot flood, and the connection limits clamped to the process's file descriptors.
// Everything here is thread-safe unless it says otherwise.
#pragma once

#include <boost/asio/ip/address.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "server/settings.h"

namespace iris::server {

using Clock = std::chrono::steady_clock;

// The address a limit counts by: an IPv4 address (a v4-mapped IPv6 one as IPv4), or the /64 of an
// IPv6 address (one host usually has a whole /64).
std::string peer_key(const boost::asio::ip::address& address);

// `rate` tokens a second up to `burst`; starts full. Not thread-safe (one strand or a lock owns it).
class TokenBucket {
public:
    TokenBucket(double rate, double burst) : rate_(rate), burst_(burst), tokens_(burst) {}
    bool take(Clock::time_point now = Clock::now());
    // Milliseconds until a token is there (0 when one is).
    int64_t wait_ms(Clock::time_point now = Clock::now());
    bool full(Clock::time_point now = Clock::now());

private:
    void refill(Clock::time_point now);
    double rate_, burst_, tokens_;
    Clock::time_point last_ = Clock::now();
};

// A token bucket per key. At most `max_keys` keys are tracked; beyond that (many addresses at once)
// the newcomers share one bucket, so that the table stays bounded whatever the number of peers.
class RateLimiter {
public:
    RateLimiter(double rate, double burst, size_t max_keys = 4096) : rate_(rate), burst_(burst), max_keys_(max_keys) {}
    bool allow(const std::string& key);

private:
    std::mutex mutex_;
    double rate_, burst_;
    size_t max_keys_;
    std::map<std::string, TokenBucket> buckets_;
    TokenBucket overflow_{rate_, burst_};
};

// At most `total` places, at most `per_peer` of them held by one key. A place is held by the
// returned pointer and given back when the last copy of it goes.
class PeerLimit {
public:
    PeerLimit(int total, int per_peer);
    std::shared_ptr<void> take(const std::string& key);  // nullptr when either ceiling is reached
    int open() const;
    int open(const std::string& key) const;
    int total() const { return state_->total; }

private:
    struct State {
        mutable std::mutex mutex;
        std::map<std::string, int> held;
        int open = 0, total = 0, per_peer = 0;
    };
    std::shared_ptr<State> state_ = std::make_shared<State>();
};

// Connections that have proven nothing yet (no secret, no token), oldest first, at most `max` of
// them and `per_key` of one key: admitting one more lets the oldest of them (of its key, when the
// key has its share) go, so that nobody can hold these places by opening connections and waiting;
// an honest peer proves itself in its first message, long before it would be the oldest.
template <class T>
class Probation {
public:
    Probation(size_t max, size_t per_key) : max_(max), per_key_(per_key) {}
    // Adds `item`; returns the one to let go (nullptr when there is room). `let_go` is not called here.
    std::shared_ptr<T> admit(const std::string& key, const std::shared_ptr<T>& item) {
        std::lock_guard lock(mutex_);
        std::erase_if(items_, [](const Entry& e) { return e.item.expired(); });
        std::shared_ptr<T> out;
        size_t of_key = 0;
        for (const Entry& e : items_) of_key += e.key == key;
        auto oldest = items_.end();
        if (of_key >= per_key_) {
            oldest = std::find_if(items_.begin(), items_.end(), [&](const Entry& e) { return e.key == key; });
        } else if (items_.size() >= max_) {
            oldest = items_.begin();
        }
        if (oldest != items_.end()) {
            out = oldest->item.lock();
            items_.erase(oldest);
        }
        items_.push_back({key, item});
        return out;
    }
    // The item proved itself (or ended): it leaves probation.
    void leave(const T* item) {
        std::lock_guard lock(mutex_);
        std::erase_if(items_, [&](const Entry& e) {
            auto p = e.item.lock();
            return !p || p.get() == item;
        });
    }
    size_t size() {
        std::lock_guard lock(mutex_);
        std::erase_if(items_, [](const Entry& e) { return e.item.expired(); });
        return items_.size();
    }

private:
    struct Entry {
        std::string key;
        std::weak_ptr<T> item;
    };
    std::mutex mutex_;
    std::deque<Entry> items_;
    size_t max_, per_key_;
};

// Lines for the server's log from one source (a peer, a simulation): at most `rate` a second after
// a burst; the lines left out are counted and said with the next line that goes out.
class LogLimiter {
public:
    LogLimiter(double rate, double burst) : bucket_(rate, burst) {}
    void line(const std::string& text);  // writes "text\n" to standard error, or counts it

private:
    std::mutex mutex_;
    TokenBucket bucket_;
    uint64_t left_out_ = 0;
};

// The process's file descriptors: the soft limit raised to the hard one where allowed, then the
// connection limits scaled down, in proportion, until every connection the limits admit (and what
// the server holds besides) has a descriptor. Returns one line saying what was clamped, or "".
std::string clamp_to_descriptors(Settings& settings, long* descriptors = nullptr);

// Descriptors the server keeps for itself beyond the connections (listeners, epoll, timers, the
// web files it reads, standard streams).
constexpr int kSpareDescriptors = 64;

}  // namespace iris::server
