// The simulation's link against a plain listener: introduction first, order kept, reconnects,
// and a slow or absent server never blocks the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "net/payloads.h"
#include "net/sim_link.h"
#include "socket_peer.h"

using namespace iris::net;
using namespace std::chrono_literals;
using iris::test::Listener;
using iris::test::Peer;

namespace {
SimLink::Introduction introduction(std::atomic<int>* calls = nullptr) {
    return [calls] {
        if (calls) ++*calls;
        return std::vector<Message>{make_text(MessageId::VisName, "linktest"), make_image_size({64, 32})};
    };
}

SimLink::Options options(uint16_t port) {
    SimLink::Options o;
    o.port = port;
    o.retry_min = 20ms;
    o.retry_max = 200ms;
    return o;
}

template <class F>
bool eventually(F condition, std::chrono::milliseconds timeout = 5000ms) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (condition()) return true;
        std::this_thread::sleep_for(5ms);
    }
    return condition();
}

Message big_frame(size_t bytes) { return Message{MessageId::Image, std::vector<uint8_t>(bytes, 7)}; }
}  // namespace

TEST(SimLink, IntroducesThenSendsInOrderAndReceivesInOrder) {
    Listener listener;
    SimLink link(options(listener.port()), introduction());
    Peer server(listener.accept_one());
    ASSERT_TRUE(server.valid());
    auto first = server.receive();
    ASSERT_TRUE(first);
    EXPECT_EQ(decode_text(*first), "linktest");
    EXPECT_EQ(decode_image_size(*server.receive()).width, 64u);
    ASSERT_TRUE(eventually([&] { return link.connected(); }));
    for (uint64_t i = 0; i < 50; ++i) link.send(make_time_step(i));
    for (uint64_t i = 0; i < 50; ++i) {
        auto m = server.receive();
        ASSERT_TRUE(m);
        EXPECT_EQ(decode_time_step(*m), i);
    }
    for (int i = 0; i < 20; ++i) server.send(make_scalar(MessageId::Weighting, float(i) / 20));
    server.send(make_scalar(MessageId::Weighting, 7.0f));  // out of range: answered, counted, not handed out
    server.send(make_empty(MessageId::SimPause));
    std::vector<SimLink::Received> got;
    ASSERT_TRUE(eventually([&] {
        for (auto& r : link.poll()) got.push_back(std::move(r));
        return got.size() == 21;
    }));
    for (int i = 0; i < 20; ++i) {
        EXPECT_EQ(got[i].seq, uint64_t(i + 1));
        EXPECT_FLOAT_EQ(decode_scalar(got[i].message), float(i) / 20);
    }
    EXPECT_EQ(got[20].message.id, MessageId::SimPause);
    EXPECT_EQ(got[20].seq, 22u);
    EXPECT_EQ(link.applied(), 22u);
    auto error = server.receive(MessageId::Error);
    ASSERT_TRUE(error);
    EXPECT_NE(decode_text(*error).find("Weighting"), std::string::npos);
    link.close();
    EXPECT_TRUE(server.receive(MessageId::CloseConnection).has_value());
}

TEST(SimLink, ReconnectsAndIntroducesAgain) {
    Listener listener;
    std::atomic<int> calls{0};
    SimLink link(options(listener.port()), introduction(&calls));
    {
        Peer server(listener.accept_one());
        ASSERT_TRUE(server.receive(MessageId::ImageSize));
        server.send(make_empty(MessageId::SimPlay));
        ASSERT_TRUE(eventually([&] { return link.poll().size() == 1; }));
        EXPECT_EQ(link.applied(), 1u);
    }  // the server goes away
    Peer again(listener.accept_one());
    ASSERT_TRUE(again.valid());
    auto name = again.receive();
    ASSERT_TRUE(name);
    EXPECT_EQ(name->id, MessageId::VisName);
    EXPECT_EQ(calls.load(), 2);
    ASSERT_TRUE(eventually([&] { return link.connections() == 2; }));
    EXPECT_EQ(link.applied(), 0u);  // counting starts again on the new connection
}

TEST(SimLink, AbsentServerDropsFramesWithoutBlocking) {
    uint16_t port;
    {
        Listener probe;
        port = probe.port();
    }  // nothing listens there now
    SimLink link(options(port), introduction());
    auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 100; ++i) link.send_frame(big_frame(1 << 16));
    EXPECT_LT(std::chrono::steady_clock::now() - start, 500ms);
    EXPECT_EQ(link.frames_dropped(), 100u);
    EXPECT_FALSE(link.connected());
    EXPECT_TRUE(eventually([&] { return !link.last_error().empty(); }));
}

TEST(SimLink, StalledServerDropsOldestFramesAndNeverBlocks) {
    Listener listener;
    SimLink link(options(listener.port()), introduction());
    Peer server(listener.accept_one());  // accepts, then never reads
    ASSERT_TRUE(eventually([&] { return link.connected(); }));
    auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 200; ++i) link.send_frame(big_frame(1 << 20));
    auto took = std::chrono::steady_clock::now() - start;
    EXPECT_LT(took, 2s);  // copies of 200 MiB at most; no waiting on the socket
    EXPECT_GE(link.frames_dropped(), 150u);
    EXPECT_LE(link.frames_sent(), 50u);
}

TEST(SimLink, UnpolledBytesAreBoundedAndNothingIsLost) {
    // A server that sends faster than the simulation polls: reading pauses at the byte bound
    // (so one poll hands over a bounded amount), and every message still arrives, in order.
    Listener listener;
    SimLink::Options o = options(listener.port());
    o.inbox_bytes = 256u << 10;
    SimLink link(o, introduction());
    Peer server(listener.accept_one());
    ASSERT_TRUE(server.receive(MessageId::ImageSize));
    std::string pad(60000, ' ');
    const int count = 40;  // 40 x 60 KB: about nine times the bound
    std::thread sender([&] {
        for (int i = 0; i < count; ++i)
            server.send(make_json_text(MessageId::SceneUpdate, "{\"step\": 0.5" + pad + ", \"iso_value\": " + std::to_string(i) + "}"));
    });
    std::this_thread::sleep_for(300ms);  // let the link read as far as it will
    std::vector<SimLink::Received> got = link.poll();
    size_t bytes = 0;
    for (auto& r : got) bytes += r.message.payload.size();
    EXPECT_LE(bytes, o.inbox_bytes + 17 * 65536 + 60100u) << "one poll handed over " << bytes << " bytes";
    EXPECT_LT(got.size(), size_t(count));
    ASSERT_TRUE(eventually([&] {
        for (auto& r : link.poll()) got.push_back(std::move(r));
        return got.size() == size_t(count);
    }));
    sender.join();
    for (int i = 0; i < count; ++i) EXPECT_EQ(got[size_t(i)].seq, uint64_t(i + 1));
}

TEST(SimLink, AuthenticatesBeforeItsIntroduction) {
    Listener listener;
    SimLink::Options o = options(listener.port());
    o.secret = "link-secret";
    SimLink link(o, introduction());
    Peer server(listener.accept_one());
    auto first = server.receive();
    ASSERT_TRUE(first);
    ASSERT_EQ(first->id, MessageId::Authenticate);
    Authentication a = decode_authenticate(*first);
    EXPECT_EQ(a.secret, "link-secret");
    EXPECT_EQ(a.run, link.run());
    EXPECT_EQ(decode_text(*server.receive()), "linktest");
}

// A server that refuses every introduction (Error, then closed: a wrong secret, a name in use) is
// asked ever more rarely: the wait doubles up to retry_max and is not cut short by the frames the
// simulation keeps sending; the refusal is logged once. Before, the link reconnected at once, every
// time (thousands of connections, and as many log lines, in seconds).
TEST(SimLink, RefusedLinkBacksOffAndSaysWhyOnce) {
    Listener listener;
    SimLink::Options o = options(listener.port());  // waits of 10..20 ms doubling up to 100..200 ms
    std::atomic<int> lines{0};
    std::string said;
    std::mutex said_mutex;
    o.log = [&](const std::string& line) {
        std::lock_guard lock(said_mutex);
        said = line;
        ++lines;
    };
    SimLink link(o, introduction());
    std::atomic<bool> done{false};
    std::thread sender([&] {  // as the plugin does: a frame every few milliseconds, whatever the link's state
        while (!done) {
            link.send_frame(big_frame(100));
            std::this_thread::sleep_for(2ms);
        }
    });
    int accepted = 0;
    auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < 1500ms) {
        int fd = listener.accept_one(100ms);
        if (fd < 0) continue;
        ++accepted;
        Peer peer(fd);
        peer.send(make_error("Authenticate: wrong simulation secret; closed"));
        // As the server does: no more to say, the rest of the introduction read and dropped (a
        // close with unread bytes would reset the connection before the link reads the Error).
        ::shutdown(fd, SHUT_WR);
        peer.closed_by_peer(500ms);
    }
    done = true;
    sender.join();
    // Waits of at least 10, 20, 40, 80 ms, then at least 100 ms each: in 1.5 s at most
    // 1 + 4 + 1.35 s / 100 ms < 20 connections (the count is the property, not the time).
    EXPECT_LE(accepted, 20);
    EXPECT_GE(accepted, 4);  // and it does keep trying
    EXPECT_GE(link.refusals(), uint64_t(accepted - 1));
    EXPECT_EQ(lines.load(), 1) << said;
    EXPECT_NE(said.find("wrong simulation secret"), std::string::npos) << said;
}
