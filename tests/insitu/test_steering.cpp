// Steering messages applied to the view state: every message of PROTOCOL.md §1 that a simulation
// takes changes exactly what it names, and a bad one changes nothing and says why.
#include <gtest/gtest.h>

#include "insitu/steering.h"
#include "net/payloads.h"

using namespace iris;
using namespace iris::insitu;
using net::MessageId;

namespace {

const std::vector<std::string> kSources{"E_magnitude", "B_magnitude", "e_charge_density"};

ViewState fresh() {
    ViewState state;
    state.scene = initial_scene("E_magnitude", 320, 200, {16, 32, 16}, {1e-7f, 1e-7f, 1e-7f});
    return state;
}

}  // namespace

TEST(Steering, CameraWeightClipBackgroundModeIso) {
    ViewState s = fresh();
    Applied a = apply_message(s, net::make_vec3(MessageId::CameraPosition, {1e-6f, 2e-6f, 3e-6f}), kSources);
    EXPECT_TRUE(a.scene_changed);
    EXPECT_TRUE(a.error.empty());
    EXPECT_FLOAT_EQ(s.scene.camera.position.y, 2e-6f);
    apply_message(s, net::make_vec3(MessageId::CameraFocalPoint, {0, 1e-6f, 0}), kSources);
    EXPECT_FLOAT_EQ(s.scene.camera.focus.y, 1e-6f);
    apply_message(s, net::make_scalar(MessageId::Weighting, 0.25f), kSources);
    EXPECT_FLOAT_EQ(s.scene.weight_a, 0.25f);
    apply_message(s, net::make_box(MessageId::Clipping, {0.1f, 0.2f, 0.3f, 0.9f, 0.8f, 0.7f}), kSources);
    EXPECT_FLOAT_EQ(s.scene.clip.min.y, 0.2f);
    EXPECT_FLOAT_EQ(s.scene.clip.max.z, 0.7f);
    apply_message(s, net::make_vec3(MessageId::BackgroundColor, {0.5f, 0.25f, 1}), kSources);
    EXPECT_FLOAT_EQ(s.scene.background.y, 0.25f);
    apply_message(s, net::make_empty(MessageId::CompositingModeMIP), kSources);
    EXPECT_EQ(s.scene.mode, Mode::mip);
    apply_message(s, net::make_empty(MessageId::CompositingModeIsoSurface), kSources);
    EXPECT_EQ(s.scene.mode, Mode::iso);
    apply_message(s, net::make_scalar(MessageId::IsoSurfaceValue, 0.3f), kSources);
    EXPECT_FLOAT_EQ(s.scene.iso_value, 0.3f);
    apply_message(s, net::make_empty(MessageId::CompositingModeAlphaBlend), kSources);
    EXPECT_EQ(s.scene.mode, Mode::alpha);
    a = apply_message(s, net::make_scalar(MessageId::Weighting, 0.25f), kSources);
    EXPECT_FALSE(a.scene_changed) << "the same value again changes nothing";
}

TEST(Steering, DataSourcesKeepTheirTransferFunction) {
    ViewState s = fresh();
    apply_message(s, net::make_table(MessageId::TransferFunctionA, {{0, 0, 0, 0}, {1, 0, 0, 1}}), kSources);
    ASSERT_EQ(s.scene.sources.size(), 1u);
    Vec4 top = sample_transfer_function(s.scene.sources[0].transfer_function, 1.0f);
    EXPECT_FLOAT_EQ(top.x, 1.0f);
    EXPECT_FLOAT_EQ(top.y, 0.0f);
    Applied a = apply_message(s, net::make_text(MessageId::DataSourceA, "B_magnitude"), kSources);
    EXPECT_TRUE(a.scene_changed);
    EXPECT_EQ(s.scene.sources[0].name, "B_magnitude");
    top = sample_transfer_function(s.scene.sources[0].transfer_function, 1.0f);
    EXPECT_FLOAT_EQ(top.x, 1.0f);
    apply_message(s, net::make_text(MessageId::DataSourceB, "e_charge_density"), kSources);
    ASSERT_EQ(s.scene.sources.size(), 2u);
    EXPECT_EQ(s.scene.sources[1].name, "e_charge_density");
    a = apply_message(s, net::make_table(MessageId::TransferFunctionB, {{0, 0, 0, 0}, {0, 0, 1, 1}}), kSources);
    EXPECT_TRUE(a.error.empty());
    apply_message(s, net::make_text(MessageId::DataSourceB, ""), kSources);
    EXPECT_EQ(s.scene.sources.size(), 1u);
}

TEST(Steering, BadMessagesChangeNothing) {
    ViewState s = fresh();
    std::string before = scene_to_json(s.scene);
    Applied a = apply_message(s, net::make_text(MessageId::DataSourceA, "no_such_field"), kSources);
    EXPECT_NE(a.error.find("no_such_field"), std::string::npos);
    a = apply_message(s, net::make_json_text(MessageId::SceneUpdate, R"({"mode": "sideways"})"), kSources);
    EXPECT_NE(a.error.find("mode"), std::string::npos);
    a = apply_message(s, net::make_json_text(MessageId::SceneUpdate, R"({"sources": [{"name": "rho"}]})"), kSources);
    EXPECT_NE(a.error.find("rho"), std::string::npos);
    a = apply_message(s, net::make_table(MessageId::TransferFunctionB, {{0, 0, 0, 0}, {1, 1, 1, 1}}), kSources);
    EXPECT_FALSE(a.error.empty()) << "no source B yet";
    // iris-render takes up to 16384 a side; a streamed frame stays within ImageSize's 8192.
    a = apply_message(s, net::make_json_text(MessageId::SceneUpdate, R"({"image": {"width": 16384, "height": 64}})"), kSources);
    EXPECT_NE(a.error.find("8192"), std::string::npos) << a.error;
    net::Message truncated = net::make_vec3(MessageId::CameraPosition, {1, 2, 3});
    truncated.payload.resize(8);
    a = apply_message(s, truncated, kSources);
    EXPECT_FALSE(a.error.empty());
    EXPECT_EQ(scene_to_json(s.scene), before);
}

TEST(Steering, PauseWriterStreamAndRequests) {
    ViewState s = fresh();
    Applied a = apply_message(s, net::make_empty(MessageId::SimPause), kSources);
    EXPECT_TRUE(a.state_changed);
    EXPECT_TRUE(s.paused);
    a = apply_message(s, net::make_empty(MessageId::SimPause), kSources);
    EXPECT_FALSE(a.state_changed);
    apply_message(s, net::make_empty(MessageId::SimPlay), kSources);
    EXPECT_FALSE(s.paused);
    apply_message(s, net::make_empty(MessageId::PngWriterOn), kSources);
    EXPECT_TRUE(s.png_writer);
    apply_message(s, net::make_empty(MessageId::PngWriterOff), kSources);
    EXPECT_FALSE(s.png_writer);
    a = apply_message(s, net::make_stream_settings({"jpeg", 60, 2}), kSources);
    EXPECT_TRUE(a.scene_changed);
    EXPECT_EQ(s.stream.scale, 2);
    a = apply_message(s, net::make_image_request({"png", 7}), kSources);
    EXPECT_TRUE(a.image_requested);
    EXPECT_EQ(s.image_request, 7u);
    a = apply_message(s, net::make_empty(MessageId::RequestDataSources), kSources);
    EXPECT_TRUE(a.list_sources);
    a = apply_message(s, net::make_image_size({640, 480}), kSources);
    EXPECT_EQ(s.scene.width, 640);
}
