// The simulation's link against a plain listener: introduction first, order kept, reconnects,
// and a slow or absent server never blocks the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>
#include <mutex>
#include <thread>

#include "net/payloads.h"
#include "net/sim_link.h"
#include "socket_peer.h"

using namespace iris::net;
using namespace std::chrono_literals;
using iris::test::kPatience;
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
bool eventually(F condition, std::chrono::milliseconds timeout = kPatience) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (condition()) return true;
        std::this_thread::sleep_for(5ms);
    }
    return condition();
}

// A frame of `bytes` whose first four bytes are its number.
Message big_frame(size_t bytes, uint32_t number = 0) {
    Message m{MessageId::Image, std::vector<uint8_t>(bytes, 7)};
    std::memcpy(m.payload.data(), &number, sizeof number);
    return m;
}
uint32_t number_of(const Message& m) {
    uint32_t number = 0;
    std::memcpy(&number, m.payload.data(), sizeof number);
    return number;
}

// Runs `calls` on a thread of their own and fails the test if they have not returned within the
// patience. The tests below make blocking mean "never returns" (nothing ever listens, or the peer
// never reads), so the patience only turns such a hang into a failure; it bounds no speed.
template <class F>
void expect_returns(F calls, const char* what) {
    std::promise<void> done;
    std::future<void> returned = done.get_future();
    std::thread caller([&] {
        calls();
        done.set_value();
    });
    if (returned.wait_for(kPatience) != std::future_status::ready) {
        ADD_FAILURE() << what << " did not return: the calls block";
        std::fflush(stdout);
        std::_Exit(1);  // the blocked calls still hold the link: nothing here can end them
    }
    caller.join();
}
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

// Never blocks, without a clock: nothing listens on the port for the whole test, so a send_frame
// that waited for a connection (or for its frame to go out) would never return.
TEST(SimLink, AbsentServerDropsFramesWithoutBlocking) {
    uint16_t port;
    {
        Listener probe;
        port = probe.port();
    }  // nothing listens there now
    SimLink link(options(port), introduction());
    expect_returns([&] {
        for (int i = 0; i < 100; ++i) link.send_frame(big_frame(1 << 16));
    }, "100 send_frame calls with no server");
    EXPECT_EQ(link.frames_dropped(), 100u);  // each counted at once, none held for later
    EXPECT_EQ(link.frames_sent(), 0u);
    EXPECT_FALSE(link.connected());
    EXPECT_TRUE(eventually([&] { return !link.last_error().empty(); }));
}

// Never blocks and drops the oldest, without a clock: the server accepts and never reads while the
// frames are given, so once the link's socket is full it stays full. 200 frames of 1 MiB are far
// more than any socket holds: a send_frame that waited on the socket (or on room in the queue)
// would never return. Then the server reads everything: what arrives is in order, ends with the
// newest frame_queue frames (a full queue drops its oldest, never the newest), and every frame
// either arrived or was counted dropped.
TEST(SimLink, StalledServerDropsOldestFramesAndNeverBlocks) {
    Listener listener;
    SimLink link(options(listener.port()), introduction());
    Peer server(listener.accept_one());  // reads nothing until all frames are given
    ASSERT_TRUE(server.valid());
    ASSERT_TRUE(eventually([&] { return link.connected(); }));
    const uint32_t count = 200;
    expect_returns([&] {
        for (uint32_t i = 0; i < count; ++i) link.send_frame(big_frame(1 << 20, i));
    }, "200 send_frame calls to a server that reads nothing");
    EXPECT_TRUE(link.connected());
    // Given so far: sent, dropped, or still waiting (the frame_queue newest, and one being written).
    uint64_t sent = link.frames_sent(), dropped = link.frames_dropped();
    EXPECT_LE(sent + dropped, count);
    EXPECT_GE(sent + dropped + 3 + 1, count);
    EXPECT_GE(dropped, 150u) << "most frames are dropped: the socket holds a few MiB at most";

    // No frame is given from here on, so none is dropped: the server gets exactly the others.
    std::vector<uint32_t> arrived;
    while (arrived.size() < count - dropped) {
        auto m = server.receive(MessageId::Image);
        ASSERT_TRUE(m) << "frame " << arrived.size() << " of the " << count - dropped << " not dropped";
        ASSERT_EQ(m->payload.size(), size_t(1) << 20);
        arrived.push_back(number_of(*m));
    }
    for (size_t k = 1; k < arrived.size(); ++k) EXPECT_LT(arrived[k - 1], arrived[k]) << "in order";
    ASSERT_GE(arrived.size(), 3u);
    for (uint32_t newest = count - 3; newest < count; ++newest)
        EXPECT_EQ(arrived[arrived.size() - (count - newest)], newest) << "the newest frames were kept";
    EXPECT_TRUE(eventually([&] { return link.frames_sent() == arrived.size(); }));
    EXPECT_EQ(link.frames_dropped(), dropped) << "nothing dropped once no frame was given";
    std::printf("%zu of %u frames arrived (%llu sent before the server read), the rest dropped\n", arrived.size(), count,
                (unsigned long long)sent);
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
    // Not a bound: time for the link to read as far as it will. On a loaded machine it reads less
    // meanwhile, and the checks below still hold.
    std::this_thread::sleep_for(300ms);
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
