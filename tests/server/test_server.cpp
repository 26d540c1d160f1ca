// The server end to end on loopback: a stand-in simulation on the real SimLink, viewers on the
// real WebSocket client; listing, streaming, steering with acknowledgements, access, UDP list.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "net/framing.h"
#include "net/image_codec.h"
#include "server_fixture.h"
#include "socket_peer.h"
#include "test_simulation.h"

using namespace iris;
using namespace iris::test;
using json = nlohmann::json;

using Server = ServerFixture;

TEST_F(Server, ListsStreamsAndSteers) {
    TestSimulation sim(server->sim_port(), "lwfa");
    // Listed from VisName on; the rest of the introduction follows within moments.
    ASSERT_TRUE(eventually([&] { return listed("lwfa") && list()[0]["sources"].size() == 2; }));
    json entry = list()[0];
    EXPECT_EQ(entry["width"], 64);
    EXPECT_EQ(entry["sources"], json({"E_magnitude", "B_magnitude"}));

    auto v = viewer("lwfa");
    auto info = v->receive_type("Simulation", kPatience);
    ASSERT_TRUE(info);
    EXPECT_EQ((*info)["value"]["name"], "lwfa");
    EXPECT_EQ((*info)["value"]["area"].size(), 6u);
    auto frame = v->receive_frame(kPatience);
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->header.width, 64u);
    EXPECT_TRUE(frame->header_json.contains("fps"));

    // The camera moves: previews (scale 2) while it moves, full quality once it rests. A preview
    // lasts preview_hold_ms after a move, and a simulation slowed by load may render its next frame
    // later than that; so moves go on until a frame rendered after one of them is a preview, and
    // the check does not depend on how fast frames come.
    bool preview = false, full_after = false;
    uint64_t seq = 0;
    for (int move = 0; move < 50 && !preview; ++move) {
        v->send({{"type", "CameraPosition"}, {"value", {3, 2, 1 + move}}});
        auto ack = v->receive_type("Ack", kPatience);
        ASSERT_TRUE(ack);
        seq = (*ack)["seq"];
        for (;;) {  // the first frame rendered after this move
            auto f = v->receive_frame(kPatience);
            ASSERT_TRUE(f);
            if (f->header.applied < seq) continue;
            preview = f->header.scale == 2;
            break;
        }
    }
    EXPECT_TRUE(preview);
    // Once the camera rests, full size again (counted in frames, not seconds).
    for (int i = 0; i < 1000 && preview && !full_after; ++i) {
        auto f = v->receive_frame(kPatience);
        ASSERT_TRUE(f);
        full_after = f->header.applied >= seq && f->header.scale == 1;
    }
    EXPECT_TRUE(full_after);
    v->send({{"type", "SimPause"}});
    ASSERT_TRUE(v->receive_type("Ack", kPatience));
    auto paused = v->receive_type("SimState", kPatience);
    ASSERT_TRUE(paused);
    EXPECT_EQ((*paused)["value"]["paused"], true);
    EXPECT_TRUE(eventually([&] { return listed("lwfa", "paused"); }));

    v->send({{"type", "RequestImage"}, {"value", {{"format", "png"}}}});
    ASSERT_TRUE(v->receive_type("Ack", kPatience));
    bool got_png = false;
    for (int i = 0; i < 50 && !got_png; ++i) {
        auto f = v->receive_frame(kPatience);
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
    ASSERT_TRUE(b->receive_type("Simulation", kPatience));
    a->send({{"type", "SceneUpdate"}, {"value", {{"background", {0.25, 0.5, 0.75}}}}});
    ASSERT_TRUE(a->receive_type("Ack", kPatience));
    bool seen = false;
    for (int i = 0; i < 100 && !seen; ++i) {  // counted in SceneStates, not seconds
        auto s = b->receive_type("SceneState", kPatience);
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
    auto error = watcher->receive_type("Error", kPatience);
    ASSERT_TRUE(error);
    EXPECT_NE((*error)["message"].get<std::string>().find("token"), std::string::npos);
    EXPECT_TRUE(watcher->receive_frame(kPatience).has_value());  // still watching
    EXPECT_THROW(viewer("guarded", "wrong"), iris::Error);
    EXPECT_THROW(viewer("nosuchsim"), iris::Error);
    // A barrier instead of a wait: the server refused the SimPause before it answered Error, so a
    // steering message sent now reaches the simulation after anything it could have forwarded.
    auto steerer = viewer("guarded");
    steerer->send({{"type", "Weighting"}, {"value", 0.5}});
    ASSERT_TRUE(steerer->receive_type("Ack", kPatience));
    ASSERT_TRUE(eventually([&] {
        for (auto& m : sim.received())
            if (m.id == net::MessageId::Weighting) return true;
        return false;
    }));
    for (auto& m : sim.received()) EXPECT_NE(m.id, net::MessageId::SimPause);
}

TEST_F(Server, ViewersTokenModeRefusesWatchers) {
    server::Settings s = test_settings();
    s.viewers = server::ViewerAccess::token;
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

TEST_F(Server, ServesTheLatestPictureForTheGallery) {
    int status = 0;
    server::http_get("127.0.0.1", server->http_port(), "/api/frame?sim=nobody", &status);
    EXPECT_EQ(status, 404);
    TestSimulation sim(server->sim_port(), "gallery-sim");
    ASSERT_TRUE(eventually([&] { return listed("gallery-sim"); }));
    auto v = viewer("gallery-sim");
    auto frame = v->receive_frame(kPatience);
    ASSERT_TRUE(frame);
    // The picture a watcher would see: a JPEG of the stream's size (the name percent-encoded).
    std::string picture;
    ASSERT_TRUE(eventually([&] {
        picture = server::http_get("127.0.0.1", server->http_port(), "/api/frame?sim=gallery%2Dsim", &status);
        return status == 200;
    }));
    ASSERT_GT(picture.size(), 3u);
    EXPECT_EQ(uint8_t(picture[0]), 0xFF);  // JPEG's SOI
    EXPECT_EQ(uint8_t(picture[1]), 0xD8);
    EXPECT_EQ(net::encoded_image_problem(std::span(reinterpret_cast<const uint8_t*>(picture.data()), picture.size()), "jpeg",
                                         frame->header.width, frame->header.height, net::FrameCheck::decode),
              "");
}

TEST_F(Server, PictureNeedsTheTokenWhereWatchersDo) {
    server::Settings s = test_settings();
    s.viewers = server::ViewerAccess::token;
    start(s);
    TestSimulation sim(server->sim_port(), "private");
    ASSERT_TRUE(eventually([&] { return listed("private"); }));
    auto v = viewer("private");
    ASSERT_TRUE(v->receive_frame(kPatience));
    int status = 0;
    server::http_get("127.0.0.1", server->http_port(), "/api/frame?sim=private", &status);
    EXPECT_EQ(status, 403);
    server::http_get("127.0.0.1", server->http_port(), "/api/frame?sim=private&token=wrong", &status);
    EXPECT_EQ(status, 403);
    EXPECT_TRUE(eventually([&] {
        server::http_get("127.0.0.1", server->http_port(), "/api/frame?sim=private", &status, "secret");
        return status == 200;
    }));
    server::http_get("127.0.0.1", server->http_port(), "/api/frame?sim=private&token=secret", &status);
    EXPECT_EQ(status, 200);
}

TEST_F(Server, FinishedSimulationStaysListedAndViewersAreTold) {
    auto sim = std::make_unique<TestSimulation>(server->sim_port(), "ending");
    ASSERT_TRUE(eventually([&] { return listed("ending"); }));
    auto v = viewer("ending");
    ASSERT_TRUE(v->receive_type("Simulation", kPatience));
    sim.reset();  // sends CloseConnection
    auto closed = v->receive_type("Closed", kPatience);
    ASSERT_TRUE(closed);
    EXPECT_TRUE(eventually([&] { return listed("ending", "finished"); }));
    EXPECT_THROW(viewer("ending"), iris::Error);
    // The name is free again for a new run.
    TestSimulation again(server->sim_port(), "ending");
    EXPECT_TRUE(eventually([&] { return listed("ending", "running"); }));
}

// A connection that ends without CloseConnection (a crash, a killed rank) is told apart from a run
// that ended: the list says lost, and the viewers are told why.
TEST_F(Server, SimulationWhoseConnectionDropsIsListedAsLost) {
    auto crashing = std::make_unique<Peer>(Peer::connect_to(server->sim_port()));
    ASSERT_TRUE(crashing->introduce("crashing"));
    ASSERT_TRUE(crashing->receive(net::MessageId::StreamSettings).has_value());
    auto v = viewer("crashing");
    ASSERT_TRUE(v->receive_type("Simulation", kPatience));
    crashing.reset();  // the socket closes without a goodbye
    auto closed = v->receive_type("Closed", kPatience);
    ASSERT_TRUE(closed);
    EXPECT_NE(closed->value("message", "").find("without CloseConnection"), std::string::npos) << closed->dump();
    EXPECT_TRUE(eventually([&] { return listed("crashing", "lost"); }));
    // A run that said SimState finished before its connection went is finished, not lost.
    auto ending = std::make_unique<Peer>(Peer::connect_to(server->sim_port()));
    ASSERT_TRUE(ending->introduce("ending", kSimSecret, 2));
    ASSERT_TRUE(ending->send(net::make_sim_state({false, false, 10, true})));
    ASSERT_TRUE(eventually([&] { return listed("ending", "finished"); }));
    ending.reset();
    EXPECT_TRUE(eventually([&] { return listed("ending", "finished") && !listed("ending", "lost"); }));
}

// A finished simulation whose viewers stay (a browser tab left open) keeps nothing of the server's:
// its place under the connection limit is free for the next run at once.
TEST_F(Server, FinishedSimulationGivesBackItsConnectionWhileViewersStay) {
    server::Settings s = test_settings();
    s.max_simulations = 1;
    start(s);
    std::vector<std::unique_ptr<server::ViewerClient>> staying;
    for (int run = 0; run < 3; ++run) {
        std::string name = "run-" + std::to_string(run);
        auto sim = std::make_unique<TestSimulation>(server->sim_port(), name);
        ASSERT_TRUE(eventually([&] { return listed(name); })) << name << " was not let in";
        staying.push_back(viewer(name));
        ASSERT_TRUE(staying.back()->receive_type("Simulation", kPatience));
        sim.reset();
        ASSERT_TRUE(staying.back()->receive_type("Closed", kPatience));
        EXPECT_FALSE(staying.back()->closed());
    }
}

// A simulation may drop a requested frame (its queue is bounded): the request is given up after a
// while so that its client may ask again, and a late answer goes to nobody, not to every viewer.
TEST_F(Server, UnansweredImageRequestIsGivenUp) {
    server::Settings s = test_settings();
    s.image_request_timeout_ms = 300;
    start(s);
    Peer sim = Peer::connect_to(server->sim_port());
    ASSERT_TRUE(sim.introduce("dropping"));
    ASSERT_TRUE(sim.receive(net::MessageId::StreamSettings).has_value());
    auto asking = viewer("dropping", "");
    auto other = viewer("dropping", "");
    ASSERT_TRUE(asking->receive_type("Simulation", kPatience));
    ASSERT_TRUE(other->receive_type("Simulation", kPatience));
    const json request = {{"type", "RequestImage"}, {"value", {{"format", "png"}}}};
    auto asked = std::chrono::steady_clock::now();
    asking->send(request);
    ASSERT_TRUE(asking->receive_type("Ack", kPatience));
    auto first = sim.receive(net::MessageId::RequestImage);
    ASSERT_TRUE(first.has_value());
    asking->send(request);
    auto busy = asking->receive_type("Error", kPatience);
    ASSERT_TRUE(busy);
    EXPECT_NE(busy->value("message", "").find("still on its way"), std::string::npos) << busy->dump();
    // Given up after request_timeout_ms: asking again is refused as busy until then, and
    // acknowledged once it has passed (whenever a loaded machine gets there; not before it).
    bool acknowledged = false;
    for (int attempt = 0; attempt < 1000 && !acknowledged; ++attempt) {
        std::this_thread::sleep_for(20ms);
        asking->send(request);
        json answer = json::object();
        while (answer.value("type", "") != "Ack" && answer.value("type", "") != "Error") {
            auto reply = asking->receive(kPatience);
            ASSERT_TRUE(reply);
            if (reply->text) answer = json::parse(reply->data);
        }
        acknowledged = answer["type"] == "Ack";
        if (!acknowledged) {
            EXPECT_NE(answer.value("message", "").find("still on its way"), std::string::npos) << answer.dump();
        }
    }
    EXPECT_TRUE(acknowledged);
    EXPECT_GE(std::chrono::steady_clock::now() - asked, std::chrono::milliseconds(s.image_request_timeout_ms))
        << "the request was given up before its time";
    // The answer to the first request comes after all: nobody gets it.
    std::vector<uint8_t> rgb(16 * 16 * 3, 128);
    net::ImageHeader h;
    h.width = h.height = 16;
    h.format = "png";
    h.request = net::decode_image_request(*first).request;
    std::vector<uint8_t> png = net::encode_png(rgb.data(), 16, 16);
    h.bytes = png.size();
    ASSERT_TRUE(sim.send(net::make_image(h, png)));
    // Then a stream frame: a barrier, as the server takes the simulation's messages in order. The
    // first frame either viewer gets is that one, not the late answer.
    net::ImageHeader stream = h;
    stream.format = "jpeg";
    stream.request = 0;
    std::vector<uint8_t> jpeg = net::encode_jpeg(rgb.data(), 16, 16, 80);
    stream.bytes = jpeg.size();
    ASSERT_TRUE(sim.send(net::make_image(stream, jpeg)));
    for (auto* viewer : {other.get(), asking.get()}) {
        auto f = viewer->receive_frame(kPatience);
        ASSERT_TRUE(f);
        EXPECT_EQ(f->header.request, 0u);
        EXPECT_EQ(f->header.format, "jpeg");
    }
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
    EXPECT_TRUE(eventually([&] { return listed("survivor"); }));
    EXPECT_GE(sim.link().connections(), 2u);
    auto v = viewer("survivor");
    EXPECT_TRUE(v->receive_frame(kPatience).has_value());
}

TEST_F(Server, ServesTheWebClientFromItsFolderOnly) {
    std::filesystem::path web = std::filesystem::temp_directory_path() / ("iris-web-" + std::to_string(::getpid()));
    std::filesystem::create_directories(web / "sub");
    std::ofstream(web / "index.html") << "<!doctype html><title>iris</title>";
    std::ofstream(web / "app.js") << "console.log('iris');";
    std::filesystem::create_symlink("/etc/hostname", web / "leak");
    server::Settings s = test_settings();
    s.web_dir = web.string();
    start(s);
    int status = 0;
    EXPECT_NE(server::http_get("127.0.0.1", server->http_port(), "/", &status).find("<title>iris</title>"), std::string::npos);
    EXPECT_EQ(status, 200);
    EXPECT_EQ(server::http_get("127.0.0.1", server->http_port(), "/app.js?v=2", &status), "console.log('iris');");
    EXPECT_EQ(status, 200);
    server::http_get("127.0.0.1", server->http_port(), "/leak", &status);
    EXPECT_EQ(status, 404);  // a link out of the folder
    server::http_get("127.0.0.1", server->http_port(), "/sub/", &status);
    EXPECT_EQ(status, 404);
    server::http_get("127.0.0.1", server->http_port(), "/sub/../../etc/hostname", &status);
    EXPECT_EQ(status, 404);
    std::filesystem::remove_all(web);
}

TEST_F(Server, FixedQualityKeepsFullResolutionWhileTheCameraMoves) {
    TestSimulation sim(server->sim_port(), "fixed");
    ASSERT_TRUE(eventually([&] { return listed("fixed"); }));
    auto v = viewer("fixed");
    v->send({{"type", "Quality"}, {"value", {{"quality", 70}, {"adaptive", false}}}});
    ASSERT_TRUE(v->receive_type("Ack", kPatience));
    v->send({{"type", "CameraPosition"}, {"value", {0, 1, 2}}});
    auto ack = v->receive_type("Ack", kPatience);
    ASSERT_TRUE(ack);
    uint64_t seq = (*ack)["seq"];
    int checked = 0;
    for (int i = 0; i < 100 && checked < 5; ++i) {
        auto f = v->receive_frame(kPatience);
        ASSERT_TRUE(f);
        if (f->header.applied < seq) continue;
        EXPECT_EQ(f->header.scale, 1);
        EXPECT_EQ(f->header.quality, 70);
        ++checked;
    }
    EXPECT_EQ(checked, 5);
}

TEST_F(Server, VanishingClientsLeaveTheOthersServed) {
    TestSimulation sim(server->sim_port(), "busy", 320, 240, 60);
    ASSERT_TRUE(eventually([&] { return listed("busy"); }));
    auto steady = viewer("busy");
    for (int round = 0; round < 20; ++round) {
        auto gone = viewer("busy", round % 2 ? "" : "secret");
        gone->receive(std::chrono::milliseconds(round % 5));  // somewhere in the middle of a frame, or not
    }  // each one's socket closes without a WebSocket goodbye
    // The steady viewer is still served: frames of later steps than any before the others
    // vanished keep coming (counted in frames, not in seconds).
    const uint64_t after = sim.step();
    int later = 0;
    for (int i = 0; i < 1000 && later < 6; ++i) {
        auto f = steady->receive_frame(kPatience);
        ASSERT_TRUE(f);
        if (f->header.step > after) ++later;
    }
    EXPECT_EQ(later, 6);
    EXPECT_TRUE(eventually([&] { return list()[0]["viewers"] == 1; }));
    std::printf("the link sent %llu frames and dropped %llu\n", (unsigned long long)sim.link().frames_sent(),
                (unsigned long long)sim.link().frames_dropped());
    // A count, not a time: a server that stopped reading the simulation (waiting on a vanished
    // client) would leave its link dropping every frame from then on.
    EXPECT_LT(sim.link().frames_dropped(), 10u);
}
