// The server against a peer that means harm (issue 15), on loopback with real sockets, every loop
// bounded: the simulation port without the secret, names squatted, places held without the token
// or the secret, queues and partial messages grown, frames that are not what they claim, requests
// and errors at a rate, pages of other sites, and the UDP list used to reflect traffic. Each test
// also checks that the honest peers beside the attacker are served.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <atomic>
#include <cstring>
#include <fstream>
#include <random>

#include "net/image_codec.h"
#include "server/access.h"
#include "server/simulation.h"
#include "server_fixture.h"
#include "socket_peer.h"
#include "test_simulation.h"

using namespace iris;
using namespace iris::test;
using json = nlohmann::json;
using net::MessageId;

using Attacks = ServerFixture;

namespace {

std::string error_from(Peer& peer, std::chrono::milliseconds timeout = 5000ms) {
    auto m = peer.receive(MessageId::Error, timeout);
    return m ? net::decode_text(*m) : "";
}

std::string get(uint16_t port, const std::string& target, const std::string& host = "127.0.0.1",
                const std::string& extra = "", const char* source = nullptr) {
    Peer peer = Peer::connect_to(port, source);
    return peer.ask("GET " + target + " HTTP/1.1\r\nHost: " + host + "\r\n" + extra + "Connection: close\r\n\r\n");
}

std::string upgrade_request(const std::string& sim, const std::string& host, const std::string& extra = "") {
    return "GET /ws?sim=" + sim + " HTTP/1.1\r\nHost: " + host + "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n" + extra +
           "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
}

int status_of(const std::string& line) {
    auto space = line.find(' ');
    return space == std::string::npos ? 0 : std::atoi(line.c_str() + space + 1);
}

// A named raw simulation (authenticated), ready for frames.
Peer raw_simulation(uint16_t port, const std::string& name, uint64_t run = 1) {
    Peer sim = Peer::connect_to(port);
    sim.introduce(name, kSimSecret, run);
    if (!sim.receive(MessageId::StreamSettings)) throw std::runtime_error("the raw simulation was not accepted");
    return sim;
}

std::vector<uint8_t> gradient_rgb(int w, int h) {
    std::vector<uint8_t> rgb(size_t(w) * h * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = uint8_t(i * 7);
    return rgb;
}

net::Message frame_of(const std::vector<uint8_t>& bytes, int w, int h, const std::string& format, uint64_t step = 1) {
    net::ImageHeader header;
    header.step = step;
    header.width = uint32_t(w);
    header.height = uint32_t(h);
    header.format = format;
    return net::make_image(header, bytes);
}

// How many of the server's simulations the list shows.
size_t listed_count(ServerFixture& f) { return f.list().size(); }

}  // namespace

// --- the simulation port ------------------------------------------------------------------------

TEST_F(Attacks, SimulationPortAdmitsOnlyTheSecret) {
    // No Authenticate: refused and closed, whatever comes instead.
    Peer bare = Peer::connect_to(server->sim_port());
    bare.send(net::make_text(MessageId::VisName, "fake"));
    EXPECT_NE(error_from(bare).find("authenticate first"), std::string::npos);
    EXPECT_TRUE(bare.closed_by_peer());
    // A wrong secret: refused and closed, and the secret is not quoted back.
    Peer wrong = Peer::connect_to(server->sim_port());
    wrong.introduce("fake", "guessed-secret");
    std::string line = error_from(wrong);
    EXPECT_NE(line.find("wrong simulation secret"), std::string::npos) << line;
    EXPECT_EQ(line.find("guessed"), std::string::npos) << line;
    EXPECT_TRUE(wrong.closed_by_peer());
    EXPECT_EQ(listed_count(*this), 0u);
    // The real link with a wrong secret is never listed, and backs off (SimLink.RefusedLinkBacksOff...).
    TestSimulation stranger(server->sim_port(), "stranger", 64, 48, 50, "not-the-secret");
    EXPECT_TRUE(eventually([&] { return stranger.link().refusals() >= 2; }));
    // The server's Error reaches it before the close (no reset discards it): it can say why.
    EXPECT_NE(stranger.link().last_error().find("wrong simulation secret"), std::string::npos) << stranger.link().last_error();
    EXPECT_FALSE(listed("stranger", ""));
    TestSimulation real(server->sim_port(), "real");
    EXPECT_TRUE(eventually([&] { return listed("real"); }));
}

// 1000 fake introductions (the attack that took all 256 names before the secret): none takes a
// name or a place, and a real simulation is listed at once afterwards and while they go on.
TEST_F(Attacks, FakeIntroductionsTakeNoNames) {
    std::atomic<bool> done{false};
    std::atomic<int> sent{0};
    std::thread attacker([&] {
        for (int i = 0; i < 1000 && !done; ++i) {
            try {
                // From many addresses, as a local user could: per-address limits alone would not hold.
                std::string source = "127.0.1." + std::to_string(1 + i % 250);
                Peer fake = Peer::connect_to(server->sim_port(), source.c_str());
                fake.send(net::make_text(MessageId::VisName, "fake-" + std::to_string(i)));
                ++sent;
            } catch (const std::exception&) {
            }
        }
    });
    TestSimulation real(server->sim_port(), "real-during");
    EXPECT_TRUE(eventually([&] { return listed("real-during"); }, 10000ms));
    attacker.join();
    EXPECT_GT(sent.load(), 900);
    EXPECT_EQ(listed_count(*this), 1u);  // no fake-N ever listed
    TestSimulation after(server->sim_port(), "real-after");
    EXPECT_TRUE(eventually([&] { return listed("real-after"); }));
}

// A name belongs to the run that holds it: another authenticated run is refused it, the same run
// reconnecting (its old connection lost without the server noticing) takes it back.
TEST_F(Attacks, NameBelongsToItsRun) {
    Peer first = raw_simulation(server->sim_port(), "owned", 111);
    Peer other = Peer::connect_to(server->sim_port());
    other.introduce("owned", kSimSecret, 222);
    EXPECT_NE(error_from(other).find("in use"), std::string::npos);
    EXPECT_TRUE(other.closed_by_peer());
    Peer again = raw_simulation(server->sim_port(), "owned", 111);  // the same run: accepted
    EXPECT_TRUE(first.closed_by_peer());                             // and its old connection let go
    EXPECT_TRUE(eventually([&] { return listed("owned"); }));
    auto v = viewer("owned");
    ASSERT_TRUE(v->receive_type("Simulation", 5s));
    std::vector<uint8_t> rgb = gradient_rgb(32, 16);
    again.send(frame_of(net::encode_jpeg(rgb.data(), 32, 16, 80), 32, 16, "jpeg", 5));
    auto f = v->receive_frame(5s);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->header.step, 5u);
}

// Connections that have not authenticated hold no place for long: more of them than the pool (or
// than an address's share) lets the oldest go, so that a real simulation always gets in.
TEST_F(Attacks, UnauthenticatedConnectionsHoldNoPlaces) {
    server::Settings s = test_settings();
    s.max_unauthenticated = 8;
    s.unauthenticated_per_peer = 4;
    start(s);
    std::vector<Peer> idle;
    for (int i = 0; i < 20; ++i) {
        idle.push_back(Peer::connect_to(server->sim_port(), "127.0.2.1"));
        std::this_thread::sleep_for(2ms);  // in order of arrival
    }
    int let_go = 0;
    for (auto& p : idle) let_go += p.closed_by_peer(100ms);
    EXPECT_GE(let_go, 16);  // one address: at most 4 stay
    std::vector<Peer> many;
    for (int i = 0; i < 30; ++i) {
        many.push_back(Peer::connect_to(server->sim_port(), ("127.0.3." + std::to_string(1 + i)).c_str()));
        std::this_thread::sleep_for(2ms);
    }
    let_go = 0;
    for (auto& p : many) let_go += p.closed_by_peer(100ms);
    EXPECT_GE(let_go, 22);  // all addresses together: at most 8 stay
    TestSimulation real(server->sim_port(), "real");  // while they are held
    EXPECT_TRUE(eventually([&] { return listed("real"); }));
}

// A simulation that begins a message and never ends it is let go after message_timeout_ms; the
// bytes it held go with it.
TEST_F(Attacks, PartialMessageHasADeadline) {
    server::Settings s = test_settings();
    s.message_timeout_ms = 300;
    start(s);
    Peer sim = raw_simulation(server->sim_port(), "partial");
    std::vector<uint8_t> head(8);
    uint32_t id = uint32_t(MessageId::Image), length = 60u << 20;
    std::memcpy(head.data(), &id, 4);
    std::memcpy(head.data() + 4, &length, 4);
    head.resize(8 + 100000, 1);  // 100 kB of a 60 MiB image, then nothing
    ASSERT_TRUE(sim.send_bytes(head));
    EXPECT_TRUE(sim.closed_by_peer(5000ms));
    EXPECT_TRUE(eventually([&] { return listed("partial", "lost"); }));
    // A slow but steady simulation is not: its messages complete, each within the deadline.
    Peer steady = raw_simulation(server->sim_port(), "steady", 2);
    for (int i = 0; i < 6; ++i) {
        ASSERT_TRUE(steady.send(net::make_time_step(uint64_t(i))));
        std::this_thread::sleep_for(100ms);
    }
    EXPECT_FALSE(steady.closed_by_peer(200ms));
}

// Messages under way are bounded in bytes for all simulations together: past the budget, one that
// holds more than its share is not read (TCP holds its sender back) while the others stream on.
TEST_F(Attacks, BufferedBytesAreBoundedForAllSimulations) {
    server::Settings s = test_settings();
    s.max_buffered_bytes = 4u << 20;
    start(s);
    Peer hog = raw_simulation(server->sim_port(), "hog");
    int small = 64 << 10;
    setsockopt(hog.fd(), SOL_SOCKET, SO_SNDBUF, &small, sizeof small);
    TestSimulation honest(server->sim_port(), "honest");
    ASSERT_TRUE(eventually([&] { return listed("honest"); }));
    auto v = viewer("honest");
    ASSERT_TRUE(v->receive_frame(5s));
    // A 60 MiB image sent as fast as the server takes it, without blocking: what does the server hold?
    std::vector<uint8_t> bytes(8 + (56u << 20), 3);
    uint32_t id = uint32_t(MessageId::Image), length = 60u << 20;
    std::memcpy(bytes.data(), &id, 4);
    std::memcpy(bytes.data() + 4, &length, 4);
    const size_t before = resident_bytes();
    size_t at = 0;
    auto until = std::chrono::steady_clock::now() + 2s;
    while (at < bytes.size() && std::chrono::steady_clock::now() < until) {
        ssize_t n = ::send(hog.fd(), bytes.data() + at, bytes.size() - at, MSG_DONTWAIT | MSG_NOSIGNAL);
        if (n > 0) at += size_t(n);
        else std::this_thread::sleep_for(5ms);
    }
    std::this_thread::sleep_for(200ms);
    const size_t grown = resident_bytes() > before ? resident_bytes() - before : 0;
    std::printf("the hog sent %.1f MB (the rest is in the kernel's buffers); the server's memory grew by %.1f MB, its budget is %.1f MB\n",
                at / 1e6, grown / 1e6, s.max_buffered_bytes / 1e6);
    // Without the budget the server would take all 56 MiB (a payload may be 64 MiB).
    EXPECT_LT(at, bytes.size());
#ifndef __SANITIZE_THREAD__  // ThreadSanitizer's shadow memory grows with every byte touched
    EXPECT_LT(grown, size_t(16u << 20));
#endif
    // Meanwhile the honest simulation's frames keep coming.
    int frames = 0;
    for (int i = 0; i < 20; ++i) frames += v->receive_frame(2s).has_value();
    EXPECT_EQ(frames, 20);
}

// --- frames ---------------------------------------------------------------------------------------

// A frame whose file is not what its header claims never reaches a viewer: a tiny JPEG claiming
// 8192², a "PNG" without image data, random scan data. A good frame after them does.
TEST_F(Attacks, FramesAreCheckedBeforeTheyAreForwarded) {
    Peer sim = raw_simulation(server->sim_port(), "frames");
    auto v = viewer("frames");
    ASSERT_TRUE(v->receive_type("Simulation", 5s));
    std::vector<uint8_t> rgb = gradient_rgb(64, 48);
    std::vector<uint8_t> jpeg = net::encode_jpeg(rgb.data(), 64, 48, 80), png = net::encode_png(rgb.data(), 64, 48);
    // The JPEG's headers alone, its frame header patched to 8192 x 8192.
    size_t sos = 0, sof = 0;
    for (size_t i = 0; i + 1 < jpeg.size(); ++i) {
        if (jpeg[i] == 0xff && jpeg[i + 1] == 0xc0 && !sof) sof = i;
        if (jpeg[i] == 0xff && jpeg[i + 1] == 0xda && !sos) sos = i;
    }
    std::vector<uint8_t> bomb(jpeg.begin(), jpeg.begin() + long(sos));
    bomb[sof + 5] = 0x20, bomb[sof + 6] = 0, bomb[sof + 7] = 0x20, bomb[sof + 8] = 0;
    bomb.push_back(0xff), bomb.push_back(0xd9);
    std::vector<uint8_t> no_data(png.begin(), png.begin() + 33);  // signature and IHDR
    static const uint8_t iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
    no_data.insert(no_data.end(), iend, iend + 12);
    std::vector<uint8_t> noisy = jpeg;
    for (size_t i = sos + 20; i + 2 < noisy.size(); ++i) noisy[i] = uint8_t(i * 37 + 11);
    struct Case {
        net::Message frame;
        const char* expect;
    };
    Case cases[] = {{frame_of(bomb, 8192, 8192, "jpeg"), "before any scan"},
                    {frame_of(no_data, 64, 48, "png"), "no image data"},
                    {frame_of(noisy, 64, 48, "jpeg"), "JPEG"}};
    for (auto& c : cases) {
        ASSERT_TRUE(sim.send(c.frame));
        std::string line = error_from(sim);
        EXPECT_NE(line.find(c.expect), std::string::npos) << line;
    }
    EXPECT_FALSE(v->receive_frame(300ms).has_value());
    ASSERT_TRUE(sim.send(frame_of(jpeg, 64, 48, "jpeg", 9)));
    auto good = v->receive_frame(5s);
    ASSERT_TRUE(good);
    EXPECT_EQ(good->header.step, 9u);
}

// --check-frames decode also refuses a file whose structure holds but whose data does not decode.
TEST_F(Attacks, FrameCheckDecodeRefusesBrokenData) {
    server::Settings s = test_settings();
    s.frame_check = net::FrameCheck::decode;
    start(s);
    Peer sim = raw_simulation(server->sim_port(), "decoded");
    auto v = viewer("decoded");
    ASSERT_TRUE(v->receive_type("Simulation", 5s));
    std::vector<uint8_t> rgb = gradient_rgb(64, 48);
    std::vector<uint8_t> jpeg = net::encode_jpeg(rgb.data(), 64, 48, 80);
    size_t sos = 0;
    for (size_t i = 0; i + 1 < jpeg.size(); ++i)
        if (jpeg[i] == 0xff && jpeg[i + 1] == 0xda) sos = i;
    std::vector<uint8_t> garbage = jpeg;
    std::mt19937 random(5);
    for (size_t i = sos + 14; i + 2 < garbage.size(); ++i) garbage[i] = uint8_t(random() % 255);  // no 0xff
    ASSERT_EQ(net::encoded_image_problem(garbage, "jpeg", 64, 48), "");  // the structure holds
    ASSERT_TRUE(sim.send(frame_of(garbage, 64, 48, "jpeg")));
    EXPECT_NE(error_from(sim).find("Image"), std::string::npos);
    EXPECT_FALSE(v->receive_frame(300ms).has_value());
    ASSERT_TRUE(sim.send(frame_of(jpeg, 64, 48, "jpeg", 3)));
    EXPECT_TRUE(v->receive_frame(5s).has_value());
}

// --- what one peer makes the cluster or the server do ----------------------------------------------

// Watchers' RequestImage on a paused simulation: the cluster renders at most burst + rate x time
// of them, however fast they ask; a client with the token is not held to it.
TEST_F(Attacks, WatchersImageRequestsAreRateLimited) {
    TestSimulation sim(server->sim_port(), "paused");
    ASSERT_TRUE(eventually([&] { return listed("paused"); }));
    auto steer = viewer("paused");
    steer->send({{"type", "SimPause"}});
    ASSERT_TRUE(eventually([&] { return sim.paused(); }));
    auto watcher = viewer("paused", "");
    ASSERT_TRUE(watcher->receive_type("Simulation", 5s));
    const json request = {{"type", "RequestImage"}, {"value", {{"format", "jpeg"}}}};
    auto start = std::chrono::steady_clock::now();
    int acked = 0, refused = 0, too_many = 0;
    for (int i = 0; i < 40; ++i) {
        watcher->send(request);
        for (;;) {  // the answer (Ack or Error), then its frame if it was acked
            auto in = watcher->receive(5s);
            ASSERT_TRUE(in);
            if (!in->text) continue;
            json j = json::parse(in->data);
            if (j["type"] == "Ack") {
                ++acked;
                ASSERT_TRUE(watcher->receive_frame(5s));
                break;
            }
            if (j["type"] == "Error") {
                // Refused for the rate, or because the image last acknowledged is still on its way
                // (the frame read after an Ack may be a stream frame that came first): either way
                // not rendered, and the bound on `acked` below is what the rate limit must keep.
                const std::string why = j["message"].get<std::string>();
                EXPECT_TRUE(why.find("too many images") != std::string::npos || why.find("still on its way") != std::string::npos)
                    << j.dump();
                too_many += why.find("too many images") != std::string::npos;
                ++refused;
                std::this_thread::sleep_for(20ms);
                break;
            }
        }
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const server::Settings& s = server->settings();
    std::printf("%d of 40 watcher requests reached the simulation in %.2f s, %d refused\n", acked, seconds, refused);
    EXPECT_LE(acked, int(s.watcher_image_burst + s.watcher_images_per_s * seconds) + 1);
    EXPECT_GT(refused, 0);
    std::printf("%d of the refusals for the rate\n", too_many);
    int reached = 0;
    for (auto& m : sim.received()) reached += m.id == MessageId::RequestImage;
    EXPECT_EQ(reached, acked);
    // The token's holder may still ask at once.
    steer->send(request);
    EXPECT_TRUE(steer->receive_type("Ack", 5s));
}

// A simulation's Error lines reach its viewers at most burst + rate x time, marked as the
// simulation's own (a client does not take them for answers to its messages), the rest counted.
TEST_F(Attacks, SimulationErrorsAreRateLimited) {
    Peer sim = raw_simulation(server->sim_port(), "noisy");
    auto v = viewer("noisy");
    ASSERT_TRUE(v->receive_type("Simulation", 5s));
    auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 300; ++i) ASSERT_TRUE(sim.send(net::make_error("steering needs the token " + std::to_string(i))));
    std::this_thread::sleep_for(1200ms);
    ASSERT_TRUE(sim.send(net::make_error("the last one")));
    int errors = 0;
    bool marked = true, counted = false;
    while (auto e = v->receive_type("Error", 1500ms)) {
        ++errors;
        marked &= e->value("source", "") == "simulation";
        counted |= e->value("message", "").find("left out") != std::string::npos;
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const server::Settings& s = server->settings();
    std::printf("%d of 301 simulation errors reached the viewer in %.2f s\n", errors, seconds);
    EXPECT_GT(errors, 0);
    EXPECT_LE(errors, int(s.error_burst + s.errors_per_s * seconds) + 1);
    EXPECT_TRUE(marked);
    EXPECT_TRUE(counted);
    // Steering still goes through.
    v->send({{"type", "SimPlay"}});
    EXPECT_TRUE(v->receive_type("Ack", 5s));
}

// --- the HTTP port --------------------------------------------------------------------------------

// Idle connections and half-sent requests from one address: at most clients_per_peer of them
// (and a few on probation); everybody else is served meanwhile, and the token's holder from the
// very same address too. A half-sent request is let go after request_timeout_ms.
TEST_F(Attacks, HttpPlacesWithoutTheTokenAreBoundedPerAddress) {
    server::Settings s = test_settings();
    s.clients_per_peer = 8;
    s.probation = 4;
    s.request_timeout_ms = 1500;
    s.probation_timeout_ms = 1500;
    start(s);
    TestSimulation sim(server->sim_port(), "watched");
    ASSERT_TRUE(eventually([&] { return listed("watched"); }));
    std::vector<Peer> idle;
    for (int i = 0; i < 200; ++i) {
        idle.push_back(Peer::connect_to(server->http_port(), "127.0.4.1"));
        if (i % 2) idle.back().send_bytes({'G', 'E', 'T', ' ', '/'});  // half a request
    }
    std::this_thread::sleep_for(100ms);
    int open = 0;
    for (auto& p : idle) open += !p.closed_by_peer(10ms);
    EXPECT_LE(open, 8 + 4);
    // Others are served: a list from another address, a viewer without the token.
    EXPECT_EQ(status_of(get(server->http_port(), "/api/simulations", "127.0.0.1", "", "127.0.4.2")), 200);
    EXPECT_NO_THROW(viewer("watched", ""));
    // The same address: without the token it gets 503; with it, it gets in.
    EXPECT_EQ(status_of(get(server->http_port(), "/api/simulations", "127.0.0.1", "", "127.0.4.1")), 503);
    EXPECT_EQ(status_of(get(server->http_port(), "/api/simulations", "127.0.0.1", "Authorization: Bearer secret\r\n", "127.0.4.1")),
              200);
    Peer steer = Peer::connect_to(server->http_port(), "127.0.4.1");
    std::string answer = steer.ask("GET /ws?sim=watched&token=secret HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                                   "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n");
    EXPECT_EQ(status_of(answer), 101) << answer;
    // The held ones go after the request deadline; then the address is served without the token again.
    int still = 0;
    EXPECT_TRUE(eventually([&] {
        still = 0;
        for (auto& p : idle) still += !p.closed_by_peer(20ms);
        return still == 0;
    }, 5000ms)) << still << " still open";
    EXPECT_EQ(status_of(get(server->http_port(), "/api/simulations", "127.0.0.1", "", "127.0.4.1")), 200);
}

// When clients without the token hold every place but the reserve (from many addresses, as a
// local user could), a client with the token still gets in; one without it is refused at once.
TEST_F(Attacks, ReserveIsForTheToken) {
    server::Settings s = test_settings();
    s.max_clients = 24;
    s.reserved_clients = 8;
    s.probation = 4;
    s.probation_timeout_ms = 1000;
    start(s);
    TestSimulation sim(server->sim_port(), "reserved");
    ASSERT_TRUE(eventually([&] { return listed("reserved"); }));
    std::vector<std::unique_ptr<server::ViewerClient>> watchers;
    for (int i = 0; i < 16; ++i) watchers.push_back(viewer("reserved", ""));  // every place without the token
    EXPECT_THROW(viewer("reserved", ""), iris::Error);
    int status = 0;
    EXPECT_NO_THROW(server::http_get("127.0.0.1", server->http_port(), "/api/simulations", &status, "secret"));
    EXPECT_EQ(status, 200);
    std::vector<std::unique_ptr<server::ViewerClient>> steering;
    for (int i = 0; i < 4; ++i) EXPECT_NO_THROW(steering.push_back(viewer("reserved")));
    ASSERT_EQ(steering.size(), 4u);
    EXPECT_TRUE(steering.back()->receive_frame(5s).has_value());
    EXPECT_TRUE(watchers.front()->receive_frame(5s).has_value());  // and the watchers are served too
}

// A watcher that answers every ping would stay for ever: without the token a session ends after
// watch_lifetime_s (WebSocket close 1013, try again later); one with the token does not.
TEST_F(Attacks, WatchersHaveALifetime) {
    server::Settings s = test_settings();
    s.watch_lifetime_s = 1;
    start(s);
    TestSimulation sim(server->sim_port(), "lifetime");
    ASSERT_TRUE(eventually([&] { return listed("lifetime"); }));
    auto watcher = viewer("lifetime", "");
    auto steer = viewer("lifetime");
    EXPECT_TRUE(eventually([&] { watcher->receive(10ms); steer->receive(1ms); return watcher->closed(); }, 5000ms));
    EXPECT_NE(watcher->close_reason().find("without the token"), std::string::npos) << watcher->close_reason();
    for (int i = 0; i < 20; ++i) steer->receive(10ms);
    EXPECT_FALSE(steer->closed());
    EXPECT_TRUE(steer->receive_frame(5s).has_value());
    EXPECT_TRUE(eventually([&] { return list()[0]["viewers"] == 1; }));
}

// A viewer that stops reading while large SceneStates stream (up to 512 KiB each) is cut off once
// its queue holds viewer_queue_bytes, long before its 1024 messages; the others go on.
TEST_F(Attacks, ViewerQueueIsBoundedInBytes) {
    Peer sim = raw_simulation(server->sim_port(), "scenes");
    Peer stalled = Peer::connect_to(server->http_port());
    int small = 4096;
    setsockopt(stalled.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    ASSERT_EQ(status_of(stalled.ask(upgrade_request("scenes", "127.0.0.1"))), 101);
    auto reader = viewer("scenes");
    ASSERT_TRUE(reader->receive_type("Simulation", 5s));
    ASSERT_TRUE(eventually([&] { return list()[0]["viewers"] == 2; }));
    // A valid scene of about 160 kB: a 4096-entry table.
    json table = json::array();
    for (int i = 0; i < 4096; ++i) table.push_back({0.123456, 0.234567, 0.345678, 0.456789});
    json scene = {{"sources", {{{"name", "E_magnitude"}, {"transfer_function", {{"table", table}}}}}}};
    std::string text = scene.dump();
    ASSERT_LT(text.size(), net::kMaxSceneBytes);
    const size_t limit = server->settings().viewer_queue_bytes;
    int sent = 0, seen = 0;
    for (; sent < int(3 * limit / text.size()) + 4; ++sent) {
        ASSERT_TRUE(sim.send(net::make_json_text(MessageId::SceneState, text)));
        if (reader->receive_type("SceneState", 5s)) ++seen;
    }
    EXPECT_EQ(seen, sent);
    std::printf("%d SceneStates of %zu bytes; the stalled viewer is cut off at %zu bytes queued\n", sent, text.size(), limit);
    EXPECT_TRUE(eventually([&] { return list()[0]["viewers"] == 1; }));
}

// DNS rebinding and other sites' pages: a Host that is not this server's is refused; a WebSocket
// upgrade from a page of another origin is refused; the served origin, loopback and
// --allowed-origin are taken; every answer carries the security headers.
TEST_F(Attacks, HostAndOriginPolicy) {
    server::Settings s = test_settings();
    s.allowed_origins = {"https://iris.example.org"};
    start(s);
    TestSimulation sim(server->sim_port(), "origins");
    ASSERT_TRUE(eventually([&] { return listed("origins"); }));
    const uint16_t port = server->http_port();
    const std::string self = "127.0.0.1:" + std::to_string(port);
    EXPECT_EQ(status_of(get(port, "/api/simulations", "rebound.attacker.example:" + std::to_string(port))), 403);
    EXPECT_EQ(status_of(get(port, "/api/simulations", self)), 200);
    EXPECT_EQ(status_of(get(port, "/api/simulations", "localhost:" + std::to_string(port))), 200);
    EXPECT_EQ(status_of(get(port, "/api/simulations", "iris.example.org")), 200);
    auto upgrade = [&](const std::string& host, const std::string& origin) {
        Peer peer = Peer::connect_to(port);
        return status_of(peer.ask(upgrade_request("origins", host, origin.empty() ? "" : "Origin: " + origin + "\r\n")));
    };
    EXPECT_EQ(upgrade(self, "http://evil.example"), 403);
    EXPECT_EQ(upgrade(self, "null"), 403);
    EXPECT_EQ(upgrade("evil.example", "http://evil.example"), 403);
    EXPECT_EQ(upgrade(self, "http://" + self), 101);                     // the page this server served
    EXPECT_EQ(upgrade(self, "http://localhost:3000"), 101);              // loopback
    EXPECT_EQ(upgrade("iris.example.org", "https://iris.example.org"), 101);  // behind a proxy
    EXPECT_EQ(upgrade(self, "https://iris.example.org"), 101);           // a proxy that rewrites Host
    EXPECT_EQ(upgrade(self, ""), 101);                                   // not a browser
    Peer page = Peer::connect_to(port);
    page.ask("GET /api/simulations HTTP/1.1\r\nHost: " + self + "\r\nConnection: close\r\n\r\n");
    for (const char* header : {"Content-Security-Policy: default-src 'none'", "X-Frame-Options: DENY", "Referrer-Policy: no-referrer",
                               "X-Content-Type-Options: nosniff", "frame-ancestors 'none'"})
        EXPECT_NE(page.head().find(header), std::string::npos) << header << " missing in\n" << page.head();
}

TEST(Access, HostAndOriginRules) {
    server::Settings s;
    s.uri_host = "visnode";
    EXPECT_TRUE(server::host_allowed("", s));
    EXPECT_TRUE(server::host_allowed("127.0.0.1:8080", s));
    EXPECT_TRUE(server::host_allowed("[::1]:8080", s));
    EXPECT_TRUE(server::host_allowed("10.1.2.3", s));
    EXPECT_TRUE(server::host_allowed("LocalHost:80", s));
    EXPECT_TRUE(server::host_allowed("visnode:8080", s));
    EXPECT_FALSE(server::host_allowed("visnode.evil.example", s));
    EXPECT_FALSE(server::host_allowed("evil.example:8080", s));
    EXPECT_FALSE(server::host_allowed("bad host", s));
    EXPECT_TRUE(server::origin_allowed("http://127.0.0.2:9000", "anything", s));
    EXPECT_TRUE(server::origin_allowed("http://visnode:8080", "visnode:8080", s));
    EXPECT_FALSE(server::origin_allowed("http://visnode:8081", "visnode:8080", s));
    EXPECT_TRUE(server::origin_allowed("https://visnode", "visnode", s));  // a TLS proxy passing Host on
    EXPECT_FALSE(server::origin_allowed("https://visnode", "visnode:8080", s));
    EXPECT_FALSE(server::origin_allowed("http://user@127.0.0.1", "127.0.0.1", s));
    s.allowed_origins = {"*"};
    EXPECT_TRUE(server::host_allowed("evil.example", s));
    EXPECT_TRUE(server::origin_allowed("http://evil.example", "127.0.0.1", s));
    EXPECT_EQ(server::bearer_token("Bearer abc "), "abc");
    EXPECT_EQ(server::bearer_token("Basic abc"), "");
}

// --- the UDP list ---------------------------------------------------------------------------------

// The exact 8-byte query only, a reply of at most info_reply_bytes, and replies rate-limited: the
// port cannot be used to reflect traffic many times the size of what is sent to it.
TEST_F(Attacks, UdpAnswersTheExactQueryOnlyAndBoundedly) {
    std::vector<std::unique_ptr<TestSimulation>> sims;
    for (int i = 0; i < 3; ++i) sims.push_back(std::make_unique<TestSimulation>(server->sim_port(), "udp-" + std::to_string(i)));
    ASSERT_TRUE(eventually([&] { return list().size() == 3; }));
    boost::asio::io_context io;
    boost::asio::ip::udp::socket socket(io, boost::asio::ip::udp::endpoint(boost::asio::ip::udp::v4(), 0));
    socket.non_blocking(true);
    boost::asio::ip::udp::endpoint target(boost::asio::ip::make_address("127.0.0.1"), uint16_t(server->info_port()));
    std::vector<uint8_t> query = net::encode_frame(net::make_empty(MessageId::ListVisualizations));
    auto replies = [&](std::chrono::milliseconds wait) {
        std::this_thread::sleep_for(wait);
        std::vector<size_t> sizes;
        std::vector<uint8_t> buffer(65536);
        boost::asio::ip::udp::endpoint from;
        boost::system::error_code ec;
        for (;;) {
            size_t n = socket.receive_from(boost::asio::buffer(buffer), from, 0, ec);
            if (ec) break;
            sizes.push_back(n);
        }
        return sizes;
    };
    std::vector<uint8_t> longer = query;
    longer.resize(600, 0);  // the query's 8 bytes, then more: before, answered as the query
    socket.send_to(boost::asio::buffer(longer), target);
    EXPECT_TRUE(replies(300ms).empty());
    for (int i = 0; i < 100; ++i) socket.send_to(boost::asio::buffer(query), target);
    std::vector<size_t> got = replies(300ms);
    std::printf("100 queries, %zu replies of %zu bytes\n", got.size(), got.empty() ? 0 : got[0]);
    const server::Settings& s = server->settings();
    EXPECT_GE(got.size(), 1u);
    EXPECT_LE(got.size(), size_t(s.info_reply_burst) + 3);
    for (size_t n : got) EXPECT_LE(n, s.info_reply_bytes);
}

// Each refused message costs the server a parse and an answer: a session whose messages are refused
// faster than refusals_per_s (after refusal_burst) is let go; other sessions are not touched.
TEST_F(Attacks, FloodOfRefusedMessagesEndsTheSession) {
    TestSimulation sim(server->sim_port(), "flooded");
    ASSERT_TRUE(eventually([&] { return listed("flooded"); }));
    auto flooder = viewer("flooded", "");
    auto other = viewer("flooded", "");
    ASSERT_TRUE(other->receive_type("Simulation", 5s));
    int sent = 0;
    try {
        for (; sent < 2000 && !flooder->closed(); ++sent) {
            flooder->send_raw(sent % 2 ? "not json" : R"({"type": "SimPause"})");
            flooder->receive(0ms);
        }
    } catch (const iris::Error&) {
        // the server closed the session while it was sending: that is the point
    }
    EXPECT_TRUE(eventually([&] { flooder->receive(10ms); return flooder->closed(); }));
    EXPECT_NE(flooder->close_reason().find("too many refused"), std::string::npos) << flooder->close_reason();
    std::printf("the session was let go after %d refused messages\n", sent);
    EXPECT_LT(sent, 2000);
    EXPECT_TRUE(other->receive_frame(5s).has_value());
    EXPECT_FALSE(other->closed());
}

// State a simulation feeds the server is bounded in bytes: at most kMaxSources sources of at most
// kMaxSourceBytes each (the list and every viewer copy them), and finished runs kept for the list
// at most max_finished (however many runs come and go within the minute they stay).
TEST_F(Attacks, SimulationStateIsBoundedInBytes) {
    Peer sim = raw_simulation(server->sim_port(), "sources");
    for (size_t i = 0; i < server::Simulation::kMaxSources + 10; ++i)
        ASSERT_TRUE(sim.send(net::make_text(MessageId::AvailableDataSource, std::string(100, 'a') + std::to_string(i))));
    EXPECT_NE(error_from(sim).find("more than 64 sources"), std::string::npos);
    ASSERT_TRUE(sim.send(net::make_text(MessageId::AvailableDataSource, std::string(net::kMaxSourceBytes + 1, 's'))));
    bool named_too_long = false;
    for (int i = 0; i < 20 && !named_too_long; ++i) named_too_long = error_from(sim).find("at most 128 bytes") != std::string::npos;
    EXPECT_TRUE(named_too_long);
    EXPECT_TRUE(eventually([&] { return list()[0]["sources"].size() == server::Simulation::kMaxSources; }));
    std::string body = server::http_get("127.0.0.1", server->http_port(), "/api/simulations");
    EXPECT_LT(body.size(), server::Simulation::kMaxSources * (net::kMaxSourceBytes + 3) + 1024);

    server::Registry registry(std::chrono::seconds(60), 5);
    for (int i = 0; i < 20; ++i) {
        std::string name = "run-" + std::to_string(i);
        ASSERT_EQ(registry.claim(name, nullptr, uint64_t(i + 1)), server::Registry::Claim::taken);
        server::SimulationSummary last;
        last.name = name;
        registry.finish(name, nullptr, last);
    }
    std::vector<server::SimulationSummary> kept = registry.list();
    ASSERT_EQ(kept.size(), 5u);
    EXPECT_EQ(kept.front().name, "run-15");  // the newest five
}
