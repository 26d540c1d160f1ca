// The server end to end on loopback: a stand-in simulation on the real SimLink, viewers on the
// real WebSocket client; listing, streaming, steering with acknowledgements, access, UDP list.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include "net/framing.h"
#include "server_fixture.h"
#include "test_simulation.h"

using namespace iris;
using namespace iris::test;
using json = nlohmann::json;

using Server = ServerFixture;

TEST_F(Server, ListsStreamsAndSteers) {
    TestSimulation sim(server->sim_port(), "lwfa");
    ASSERT_TRUE(eventually([&] { return listed("lwfa"); }));
    json entry = list()[0];
    EXPECT_EQ(entry["width"], 64);
    EXPECT_EQ(entry["sources"], json({"E_magnitude", "B_magnitude"}));

    auto v = viewer("lwfa");
    auto info = v->receive_type("Simulation", 5s);
    ASSERT_TRUE(info);
    EXPECT_EQ((*info)["value"]["name"], "lwfa");
    EXPECT_EQ((*info)["value"]["area"].size(), 6u);
    auto frame = v->receive_frame(5s);
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->header.width, 64u);
    EXPECT_TRUE(frame->header_json.contains("fps"));

    v->send({{"type", "CameraPosition"}, {"value", {3, 2, 1}}});
    auto ack = v->receive_type("Ack", 5s);
    ASSERT_TRUE(ack);
    uint64_t seq = (*ack)["seq"];
    // The camera moved: a preview first (scale 2), then full quality once it rests.
    bool preview = false, full_after = false;
    auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline && !full_after) {
        auto f = v->receive_frame(2s);
        ASSERT_TRUE(f);
        if (f->header.applied < seq) continue;
        if (f->header.scale == 2) preview = true;
        if (preview && f->header.scale == 1) full_after = true;
    }
    EXPECT_TRUE(preview);
    EXPECT_TRUE(full_after);
    v->send({{"type", "SimPause"}});
    ASSERT_TRUE(v->receive_type("Ack", 5s));
    auto paused = v->receive_type("SimState", 5s);
    ASSERT_TRUE(paused);
    EXPECT_EQ((*paused)["value"]["paused"], true);
    EXPECT_TRUE(eventually([&] { return listed("lwfa", "paused"); }));

    v->send({{"type", "RequestImage"}, {"value", {{"format", "png"}}}});
    ASSERT_TRUE(v->receive_type("Ack", 5s));
    bool got_png = false;
    for (int i = 0; i < 50 && !got_png; ++i) {
        auto f = v->receive_frame(2s);
        ASSERT_TRUE(f);
        got_png = f->header.format == "png" && f->header.request != 0;
    }
    EXPECT_TRUE(got_png);
}

TEST_F(Server, SteeringReachesTheSimulationInOrder) {
    TestSimulation sim(server->sim_port(), "order");
    ASSERT_TRUE(eventually([&] { return listed("order"); }));
    auto a = viewer("order");
    auto b = viewer("order");
    for (int i = 0; i < 100; ++i) (i % 2 ? a : b)->send({{"type", "Weighting"}, {"value", i / 100.0}});
    ASSERT_TRUE(eventually([&] {
        int n = 0;
        for (auto& m : sim.received()) n += m.id == net::MessageId::Weighting;
        return n == 100;
    }));
    // Each client's own messages keep their order (the two interleave in arrival order).
    std::vector<float> even, odd;
    for (auto& m : sim.received())
        if (m.id == net::MessageId::Weighting) {
            float w = net::decode_scalar(m);
            (int(std::lround(w * 100)) % 2 ? odd : even).push_back(w);
        }
    EXPECT_TRUE(std::is_sorted(even.begin(), even.end()));
    EXPECT_TRUE(std::is_sorted(odd.begin(), odd.end()));
    EXPECT_EQ(even.size(), 50u);
}

TEST_F(Server, SeveralClientsSeeTheSameState) {
    TestSimulation sim(server->sim_port(), "shared");
    ASSERT_TRUE(eventually([&] { return listed("shared"); }));
    auto a = viewer("shared");
    auto b = viewer("shared", "");  // a watcher
    ASSERT_TRUE(b->receive_type("Simulation", 5s));
    a->send({{"type", "SceneUpdate"}, {"value", {{"background", {0.25, 0.5, 0.75}}}}});
    ASSERT_TRUE(a->receive_type("Ack", 5s));
    bool seen = false;
    auto deadline = std::chrono::steady_clock::now() + 5s;
    while (!seen && std::chrono::steady_clock::now() < deadline) {
        auto s = b->receive_type("SceneState", 2s);
        ASSERT_TRUE(s);
        seen = (*s)["value"]["background"] == json({0.25, 0.5, 0.75});
    }
    EXPECT_TRUE(seen);
}

TEST_F(Server, WatchersMayNotSteerAndWrongTokensAreRefused) {
    TestSimulation sim(server->sim_port(), "guarded");
    ASSERT_TRUE(eventually([&] { return listed("guarded"); }));
    auto watcher = viewer("guarded", "");
    watcher->send({{"type", "SimPause"}});
    auto error = watcher->receive_type("Error", 5s);
    ASSERT_TRUE(error);
    EXPECT_NE((*error)["message"].get<std::string>().find("token"), std::string::npos);
    EXPECT_TRUE(watcher->receive_frame(5s).has_value());  // still watching
    EXPECT_THROW(viewer("guarded", "wrong"), iris::Error);
    EXPECT_THROW(viewer("nosuchsim"), iris::Error);
    std::this_thread::sleep_for(100ms);
    for (auto& m : sim.received()) EXPECT_NE(m.id, net::MessageId::SimPause);
}

TEST_F(Server, ViewersTokenModeRefusesWatchers) {
    server::Settings s = test_settings();
    s.viewers_need_token = true;
    start(s);
    TestSimulation sim(server->sim_port(), "private");
    ASSERT_TRUE(eventually([&] { return listed("private"); }));
    try {
        viewer("private", "");
        FAIL() << "a watcher without the token was admitted";
    } catch (const iris::Error& e) {
        EXPECT_NE(std::string(e.what()).find("403"), std::string::npos) << e.what();
        std::printf("refused: %s\n", e.what());
    }
    EXPECT_NO_THROW(viewer("private"));
}

TEST_F(Server, FinishedSimulationStaysListedAndViewersAreTold) {
    auto sim = std::make_unique<TestSimulation>(server->sim_port(), "ending");
    ASSERT_TRUE(eventually([&] { return listed("ending"); }));
    auto v = viewer("ending");
    ASSERT_TRUE(v->receive_type("Simulation", 5s));
    sim.reset();  // sends CloseConnection
    auto closed = v->receive_type("Closed", 5s);
    ASSERT_TRUE(closed);
    EXPECT_TRUE(eventually([&] { return listed("ending", "finished"); }));
    EXPECT_THROW(viewer("ending"), iris::Error);
    // The name is free again for a new run.
    TestSimulation again(server->sim_port(), "ending");
    EXPECT_TRUE(eventually([&] { return listed("ending", "running"); }));
}

TEST_F(Server, AnswersTheUdpList) {
    TestSimulation sim(server->sim_port(), "udp-listed");
    ASSERT_TRUE(eventually([&] { return listed("udp-listed"); }));
    boost::asio::io_context io;
    boost::asio::ip::udp::socket socket(io, boost::asio::ip::udp::endpoint(boost::asio::ip::udp::v4(), 0));
    boost::asio::ip::udp::endpoint target(boost::asio::ip::make_address("127.0.0.1"), uint16_t(server->info_port()));
    socket.send_to(boost::asio::buffer(net::encode_frame(net::make_empty(net::MessageId::ListVisualizations))), target);
    socket.send_to(boost::asio::buffer(std::string("garbage")), target);  // ignored
    std::vector<uint8_t> reply(65536);
    boost::asio::ip::udp::endpoint from;
    size_t n = socket.receive_from(boost::asio::buffer(reply), from);
    net::FrameDecoder decoder;
    decoder.feed(reply.data(), n);
    auto count = decoder.next();
    ASSERT_EQ(count.status, net::FrameDecoder::Status::message);
    EXPECT_EQ(net::decode_count(count.message), 1u);
    auto uri = decoder.next();
    ASSERT_EQ(uri.status, net::FrameDecoder::Status::message);
    EXPECT_EQ(net::decode_text(uri.message), "ws://127.0.0.1:" + std::to_string(server->http_port()) + "/ws?sim=udp-listed");
}

TEST_F(Server, SimLinkReconnectsToARestartedServer) {
    uint16_t port = server->sim_port();
    TestSimulation sim(port, "survivor");
    ASSERT_TRUE(eventually([&] { return listed("survivor"); }));
    server::Settings s = test_settings();
    s.sim_port = port;
    server.reset();  // killed mid-run
    start(s);
    EXPECT_TRUE(eventually([&] { return listed("survivor"); }, 10s));
    EXPECT_GE(sim.link().connections(), 2u);
    auto v = viewer("survivor");
    EXPECT_TRUE(v->receive_frame(5s).has_value());
}
