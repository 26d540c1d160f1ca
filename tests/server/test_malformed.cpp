// Malformed input from both sides against a running server: each bad message gets one Error line
// and is dropped, the connection goes on unless the stream cannot be trusted, and the server keeps
// serving everybody else. A client that stops reading does not grow the server's memory.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "net/image_codec.h"
#include "server_fixture.h"
#include "socket_peer.h"
#include "test_simulation.h"

using namespace iris;
using namespace iris::test;
using json = nlohmann::json;
using net::MessageId;

using Malformed = ServerFixture;

namespace {
std::vector<uint8_t> header(uint32_t id, uint32_t length) {
    std::vector<uint8_t> h(8);
    std::memcpy(h.data(), &id, 4);
    std::memcpy(h.data() + 4, &length, 4);
    return h;
}

std::string error_from(Peer& peer) {
    auto m = peer.receive(MessageId::Error);
    return m ? net::decode_text(*m) : "";
}

// The server still does its whole job: a fresh simulation streams to a fresh viewer.
void expect_serving(ServerFixture& f, const std::string& name) {
    TestSimulation sim(f.server->sim_port(), name);
    ASSERT_TRUE(eventually([&] { return f.listed(name); })) << name;
    auto v = f.viewer(name);
    ASSERT_TRUE(v->receive_frame(kPatience).has_value()) << name;
}

}  // namespace

TEST_F(Malformed, FromTheSimulationSide) {
    Peer sim = Peer::connect_to(server->sim_port());
    // Nothing before VisName (once authenticated: before that, nothing at all, see SimulationPortNeedsTheSecret).
    sim.send(net::make_authenticate({7, kSimSecret}));
    sim.send(net::make_time_step(1));
    EXPECT_NE(error_from(sim).find("VisName first"), std::string::npos);
    sim.send(net::make_text(MessageId::VisName, "bad name!"));
    EXPECT_NE(error_from(sim).find("VisName"), std::string::npos);
    sim.send(net::make_text(MessageId::VisName, "rawsim"));
    ASSERT_TRUE(eventually([&] { return listed("rawsim"); }));

    struct Case {
        std::vector<uint8_t> bytes;
        const char* expect;
    };
    std::vector<Case> cases;
    auto add = [&](std::vector<uint8_t> bytes, const char* expect) { cases.push_back({std::move(bytes), expect}); };
    auto framed = [](MessageId id, std::vector<uint8_t> payload) { return net::encode_frame(id, payload); };
    float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<uint8_t> unknown = header(4000, 3);
    unknown.insert(unknown.end(), 3, 0);
    add(unknown, "unknown message id 4000");
    add(framed(MessageId::ImageSize, {1, 2, 3}), "ImageSize");                                    // wrong length
    add(net::encode_frame(net::make_image_size({0, 10})), "ImageSize");                           // out of range
    add(net::encode_frame(net::make_box(MessageId::VisibleSimulationArea, {0, 0, nan, 1, 1, 1})), "finite");
    add(net::encode_frame(net::make_json_text(MessageId::SceneState, "{\"mode\": ")), "JSON");   // bad JSON
    add(net::encode_frame(net::make_json_text(MessageId::SceneState, "{\"mode\": 3}")), "mode"); // wrong type
    add(net::encode_frame(net::make_json_text(MessageId::SimState, "{\"paused\": \"yes\"}")), "SimState");
    add(net::encode_frame(net::make_empty(MessageId::SimPause)), "may send");                    // wrong direction
    add(framed(MessageId::Image, {1, 2}), "Image");
    add(net::encode_frame(net::make_image(json{{"step", 1}, {"width", 8}, {"height", 8}, {"format", "jpeg"}, {"bytes", 3}},
                                          std::vector<uint8_t>{1, 2, 3})),
        "no JPEG start marker");
    add(net::encode_frame(net::make_text(MessageId::AvailableDataSource, "")), "empty");
    add(net::encode_frame(net::make_text(MessageId::VisName, "again")), "already");
    for (auto& c : cases) {
        ASSERT_TRUE(sim.send_bytes(c.bytes));
        std::string line = error_from(sim);
        EXPECT_NE(line.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in '" << line << "'";
    }
    // The connection went on through all of that: a valid message still works.
    sim.send(net::make_image_size({32, 16}));
    EXPECT_TRUE(eventually([&] { return list()[0]["width"] == 32; }));
    // A length over the limit cannot be skipped: Error, then this connection closes.
    sim.send_bytes(header(uint32_t(MessageId::SceneState), 0x7fffffff));
    EXPECT_NE(error_from(sim).find("over the limit"), std::string::npos);
    EXPECT_TRUE(sim.closed_by_peer());
    EXPECT_TRUE(eventually([&] { return listed("rawsim", "lost"); }));

    // A frame cut short by a vanishing simulation.
    {
        Peer cut = Peer::connect_to(server->sim_port());
        cut.introduce("cut");
        std::vector<uint8_t> bytes = net::encode_frame(net::make_vec3(MessageId::BackgroundColor, {0, 0, 0}));
        bytes.resize(bytes.size() - 5);
        cut.send_bytes(bytes);
    }
    // A second simulation under a name in use is refused and closed.
    TestSimulation holder(server->sim_port(), "taken");
    ASSERT_TRUE(eventually([&] { return listed("taken"); }));
    Peer twin = Peer::connect_to(server->sim_port());
    twin.introduce("taken", kSimSecret, 99);  // another run than the holder's
    EXPECT_NE(error_from(twin).find("in use"), std::string::npos);
    EXPECT_TRUE(twin.closed_by_peer());
    expect_serving(*this, "after-sim-faults");
}

TEST_F(Malformed, FromTheClientSide) {
    TestSimulation sim(server->sim_port(), "target");
    ASSERT_TRUE(eventually([&] { return listed("target"); }));
    auto v = viewer("target");
    const char* bad[] = {
        "not json at all",
        "[1, 2, 3]",
        "{\"type\": 17}",
        "{\"type\": \"Teleport\", \"value\": 1}",
        "{\"type\": \"CameraPosition\", \"value\": [1, 2]}",
        "{\"type\": \"CameraPosition\", \"value\": [1, \"x\", 3]}",
        "{\"type\": \"CameraPosition\", \"value\": [1, 2, 1e999]}",
        "{\"type\": \"Weighting\", \"value\": -0.5}",
        "{\"type\": \"TransferFunctionA\", \"value\": [[0, 0, 0, 0]]}",
        "{\"type\": \"SceneUpdate\", \"value\": {\"colour\": 1}}",
        "{\"type\": \"SceneUpdate\", \"value\": {\"step\": -1}}",
        "{\"type\": \"SceneUpdate\", \"value\": {\"image\": {\"width\": 16384, \"height\": 64}}}",
        "{\"type\": \"Quality\", \"value\": {\"quality\": 80}, \"extra\": 1}",
        "{\"type\": \"StreamSettings\", \"value\": {\"format\": \"jpeg\", \"quality\": 5, \"scale\": 1}}",
        "{\"type\": \"CloseConnection\"}",
        "{\"type\": \"VisName\", \"value\": \"hijack\"}",
        "{\"type\": \"Quality\", \"value\": {\"quality\": 500}}",
        "{\"type\": \"RequestImage\", \"value\": {\"format\": \"tiff\"}}",
    };
    for (const char* text : bad) {
        v->send_raw(text);
        auto error = v->receive_type("Error", kPatience);
        EXPECT_TRUE(error.has_value()) << text;
    }
    v->send_raw("\x01\x02\x03", false);  // binary from a client
    EXPECT_TRUE(v->receive_type("Error", kPatience).has_value());
    v->send_raw("{\"a\": " + std::string(200, '[') + std::string(200, ']') + "}");
    EXPECT_TRUE(v->receive_type("Error", kPatience).has_value());
    // Still the same session, and it still steers.
    v->send({{"type", "IsoSurfaceValue"}, {"value", 0.3}});
    EXPECT_TRUE(v->receive_type("Ack", kPatience).has_value());
    for (auto& m : sim.received()) {
        EXPECT_NE(m.id, MessageId::CloseConnection);
        EXPECT_NE(m.id, MessageId::VisName);
    }
    // Over the text limit: WebSocket closes that one session (1009); the server goes on.
    try {
        v->send_raw("{\"type\": \"SceneUpdate\", \"value\": {\"x\": \"" + std::string(2u << 20, 'a') + "\"}}");
    } catch (const iris::Error&) {
        // The server may close before the client has written it all (broken pipe): that is the point.
    }
    EXPECT_TRUE(eventually([&] { v->receive(10ms); return v->closed(); }));
    expect_serving(*this, "after-client-faults");
}

TEST_F(Malformed, HttpRequests) {
    int status = 0;
    server::http_get("127.0.0.1", server->http_port(), "/../../etc/passwd", &status);
    EXPECT_EQ(status, 404);
    server::http_get("127.0.0.1", server->http_port(), "/%2e%2e/etc/passwd", &status);
    EXPECT_EQ(status, 404);
    server::http_get("127.0.0.1", server->http_port(), "/nothing-here", &status);
    EXPECT_EQ(status, 404);
    server::http_get("127.0.0.1", server->http_port(), "/api/simulations", &status);
    EXPECT_EQ(status, 200);
    // Headers over 64 KiB: answered and closed, nothing buffered beyond the limit.
    Peer raw = Peer::connect_to(server->http_port());
    std::string request = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + std::string(100000, 'a') + "\r\n\r\n";
    raw.send_bytes(std::vector<uint8_t>(request.begin(), request.end()));
    char reply[256] = {};
    ssize_t n = ::recv(raw.fd(), reply, sizeof reply - 1, 0);
    ASSERT_GT(n, 0);
    EXPECT_NE(std::string(reply).find("413"), std::string::npos) << reply;
    Peer junk = Peer::connect_to(server->http_port());
    std::string garbage = "\x16\x03\x01 not http\r\n\r\n";
    junk.send_bytes(std::vector<uint8_t>(garbage.begin(), garbage.end()));
    n = ::recv(junk.fd(), reply, sizeof reply - 1, 0);
    ASSERT_GT(n, 0);
    EXPECT_NE(std::string(reply, size_t(n)).find("400"), std::string::npos);
    expect_serving(*this, "after-http-faults");
}

TEST_F(Malformed, StalledClientDoesNotGrowMemoryOrStallOthers) {
    // Large frames (noise at quality 100: about 8 MB each) from a raw simulation peer as fast as the
    // server takes them.
    int w = 1600, h = 1200;
    std::vector<uint8_t> noise(size_t(w) * h * 3);
    std::mt19937 random(3);
    for (auto& b : noise) b = uint8_t(random());
    std::vector<uint8_t> jpeg = net::encode_jpeg(noise.data(), w, h, 100);
    net::ImageHeader hdr;
    hdr.width = uint32_t(w);
    hdr.height = uint32_t(h);
    std::vector<uint8_t> frame = net::encode_frame(net::make_image(hdr, jpeg));

    Peer sim = Peer::connect_to(server->sim_port());
    sim.introduce("heavy");
    sim.send(net::make_image_size({uint32_t(w), uint32_t(h)}));
    ASSERT_TRUE(eventually([&] { return listed("heavy"); }));
    // The stalled client: a WebSocket handshake, then it never reads again.
    Peer stalled = Peer::connect_to(server->http_port());
    int small = 4096;
    setsockopt(stalled.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    std::string upgrade = "GET /ws?sim=heavy HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                          "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
    stalled.send_bytes(std::vector<uint8_t>(upgrade.begin(), upgrade.end()));
    std::atomic<bool> done{false};  // the good viewer reads until then
    std::atomic<int> good_frames{0};
    std::atomic<bool> good_ready{false};
    std::thread good_reader([&] {
        auto good = viewer("heavy");
        good_ready = good->receive_type("Simulation", kPatience).has_value();
        while (!done.load())
            if (auto in = good->receive(100ms); in && !in->text) ++good_frames;  // 100 ms: how often it looks at done
    });
    ASSERT_TRUE(eventually([&] { return good_ready.load(); }));

    size_t before = resident_bytes();
    size_t peak = before;
    size_t half = 0;
    // At least 120 frames for the memory checks (20 under ThreadSanitizer, where they are off), and
    // on until the good viewer has had 11 of them (at most 600): whether others are served is
    // counted in frames while the stalled client reads nothing, not in seconds.
#ifdef __SANITIZE_THREAD__
    const int at_least = 20;
#else
    const int at_least = 120;
#endif
    int sent = 0;
    for (; sent < at_least || (good_frames.load() <= 10 && sent < 600); ++sent) {
        // A server that stopped reading the simulation (waiting on the stalled client) would never
        // take another byte: a write making no progress within the patience is that, not slowness.
        if (!sim.send_bytes_progressing(frame)) {
            ADD_FAILURE() << "the server stopped reading the simulation at frame " << sent;
            break;
        }
        peak = std::max(peak, resident_bytes());
        if (sent == 59) half = peak;
        std::this_thread::sleep_for(2ms);
    }
    if (sent <= 59) half = peak;  // fewer than 60 frames (ThreadSanitizer)
    std::this_thread::sleep_for(300ms);  // not a bound: the last frames on their way to the good viewer
    done = true;
    good_reader.join();
    // 120 frames are 950 MB; the stalled client may hold a frame or two of them, never the stream.
    std::printf("resident memory grew by %.1f MB over the first %d frames of %.1f MB past a stalled client, %.1f MB over the next %d; "
                "the good viewer got %d frames\n",
                (half - before) / 1e6, std::min(sent, 60), frame.size() / 1e6, (peak - half) / 1e6, std::max(sent - 60, 0),
                good_frames.load());
#ifndef __SANITIZE_THREAD__  // ThreadSanitizer's shadow memory grows with every byte touched
    // A few frames in flight (decoder, latest, each client's slot and write) and allocator slack,
    // then flat: the stream itself (950 MB) is never held.
    EXPECT_LT(peak - before, 20 * frame.size());
    EXPECT_LT(peak - half, 5 * frame.size());
#endif
    EXPECT_GT(good_frames.load(), 10);
    EXPECT_TRUE(listed("heavy"));
}

TEST_F(Malformed, ConnectionsBeyondTheLimitAreClosed) {
    server::Settings s = test_settings();
    s.max_clients = 3;
    s.max_simulations = 2;
    start(s);
    std::vector<Peer> held;
    for (int i = 0; i < 3; ++i) held.push_back(Peer::connect_to(server->http_port()));
    Peer over = Peer::connect_to(server->http_port());
    EXPECT_TRUE(over.closed_by_peer());
    // Simulations: their places are taken from VisName on (before it, docs/SECURITY.md: probation).
    std::vector<Peer> sims;
    for (int i = 0; i < 2; ++i) {
        sims.push_back(Peer::connect_to(server->sim_port()));
        ASSERT_TRUE(sims.back().introduce("limit-" + std::to_string(i), kSimSecret, uint64_t(10 + i)));
        ASSERT_TRUE(sims.back().receive(MessageId::StreamSettings).has_value());
    }
    Peer sim_over = Peer::connect_to(server->sim_port());
    ASSERT_TRUE(sim_over.introduce("limit-over", kSimSecret, 20));
    EXPECT_NE(error_from(sim_over).find("simulations are connected"), std::string::npos);
    EXPECT_TRUE(sim_over.closed_by_peer());
    held.clear();  // slots come back as connections close
    sims.clear();
    EXPECT_TRUE(eventually([&] {
        int status = 0;
        try {
            server::http_get("127.0.0.1", server->http_port(), "/api/simulations", &status);
        } catch (const iris::Error&) {
        }
        return status == 200;
    }));
    expect_serving(*this, "after-limits");
}

TEST_F(Malformed, UnnamedConnectionMayNotSendImages) {
    // Before VisName a peer cannot make the server buffer an image: over 1 MiB is fatal at once.
    Peer stranger = Peer::connect_to(server->sim_port());
    ASSERT_TRUE(stranger.send_bytes(header(uint32_t(MessageId::Image), net::kMaxPayload + 1)));
    EXPECT_NE(error_from(stranger).find("over the limit"), std::string::npos);
    EXPECT_TRUE(stranger.closed_by_peer());
    // Once named, the same header only waits for its bytes.
    Peer named = Peer::connect_to(server->sim_port());
    named.introduce("named");
    ASSERT_TRUE(eventually([&] { return listed("named"); }));
    ASSERT_TRUE(named.send_bytes(header(uint32_t(MessageId::Image), net::kMaxPayload + 1)));
    // Its bytes (not an image): answered with Error, which shows the server read past the header.
    ASSERT_TRUE(named.send_bytes(std::vector<uint8_t>(net::kMaxPayload + 1, 0)));
    std::string answer = error_from(named);
    EXPECT_NE(answer.find("Image"), std::string::npos) << answer;
    EXPECT_EQ(answer.find("over the limit"), std::string::npos) << answer;
    EXPECT_FALSE(named.closed_by_peer(500ms));  // a window for a close that must not come
    expect_serving(*this, "after-stranger");
}

TEST_F(Malformed, SilentSimulationConnectionIsLetGo) {
    server::Settings s = test_settings();
    // Long enough that the named peer's VisName, in the server's socket from the start, is read
    // before it even on a loaded machine; the silent one is let go once it passes.
    s.introduction_timeout_ms = 1000;
    start(s);
    Peer silent = Peer::connect_to(server->sim_port());
    Peer named = Peer::connect_to(server->sim_port());
    named.introduce("prompt");
    EXPECT_TRUE(silent.closed_by_peer());
    // Both were let in at once, so had the named one's timer been left running it would have
    // closed it by now too; the window is for that close to show.
    EXPECT_FALSE(named.closed_by_peer(500ms));
    EXPECT_TRUE(listed("prompt"));
}
