// Every payload decoder refuses wrong sizes, non-finite numbers and out-of-range values; the JSON
// form of the WebSocket round-trips through the same checks; the codecs round-trip images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <limits>
#include <random>
#include <tuple>

#include "net/image_codec.h"
#include "net/json_messages.h"
#include "net/payloads.h"

using namespace iris::net;
using json = nlohmann::json;

namespace {
Message raw(MessageId id, std::vector<uint8_t> payload) { return Message{id, std::move(payload)}; }

std::vector<uint8_t> floats(std::initializer_list<float> values) {
    std::vector<uint8_t> out(values.size() * 4);
    std::memcpy(out.data(), values.begin(), out.size());
    return out;
}

std::vector<uint8_t> gradient(int w, int h) {
    std::vector<uint8_t> rgb(size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            uint8_t* p = &rgb[(size_t(y) * w + x) * 3];
            p[0] = uint8_t(x * 255 / (w - 1));
            p[1] = uint8_t(y * 255 / (h - 1));
            p[2] = 128;
        }
    return rgb;
}

Message test_image(int w, int h, const std::string& format) {
    std::vector<uint8_t> rgb = gradient(w, h);
    std::vector<uint8_t> bytes = format == "png" ? encode_png(rgb.data(), w, h) : encode_jpeg(rgb.data(), w, h, 80);
    ImageHeader header;
    header.step = 12;
    header.width = uint32_t(w);
    header.height = uint32_t(h);
    header.format = format;
    return make_image(header, bytes);
}

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();
}  // namespace

TEST(Messages, NamesRoundTrip) {
    for (uint32_t id = 0; id < kMessageIdCount; ++id) EXPECT_EQ(uint32_t(*message_id(message_name(id))), id);
    EXPECT_EQ(message_name(MessageId::CameraPosition), "CameraPosition");
    EXPECT_FALSE(message_id("Camera"));
    EXPECT_EQ(message_name(35), "Authenticate");
    EXPECT_EQ(message_name(36), "id 36");
}

TEST(Payloads, Vec3RejectsSizeAndNonFinite) {
    EXPECT_FLOAT_EQ(decode_vec3(make_vec3(MessageId::CameraPosition, {1, -2, 3})).y, -2);
    EXPECT_THROW(decode_vec3(raw(MessageId::CameraPosition, floats({1, 2}))), ProtocolError);
    EXPECT_THROW(decode_vec3(raw(MessageId::CameraPosition, floats({1, kNaN, 2}))), ProtocolError);
    EXPECT_THROW(decode_vec3(raw(MessageId::CameraFocalPoint, floats({kInf, 0, 2}))), ProtocolError);
    EXPECT_THROW(decode_vec3(raw(MessageId::BackgroundColor, floats({0.5f, 1.5f, 0}))), ProtocolError);
    EXPECT_THROW(decode_vec3(make_scalar(MessageId::Weighting, 0.5f)), ProtocolError);  // wrong id
}

TEST(Payloads, ScalarsBoxesTables) {
    EXPECT_FLOAT_EQ(decode_scalar(make_scalar(MessageId::Weighting, 0.25f)), 0.25f);
    EXPECT_THROW(decode_scalar(make_scalar(MessageId::IsoSurfaceValue, -0.1f)), ProtocolError);
    EXPECT_THROW(decode_scalar(make_scalar(MessageId::Weighting, kNaN)), ProtocolError);
    EXPECT_NO_THROW(decode_box(make_box(MessageId::Clipping, {0, 0, 0, 1, 1, 1})));
    EXPECT_THROW(decode_box(make_box(MessageId::Clipping, {0.6f, 0, 0, 0.5f, 1, 1})), ProtocolError);
    EXPECT_THROW(decode_box(make_box(MessageId::Clipping, {0, 0, 0, 1, 1, 2})), ProtocolError);
    EXPECT_NO_THROW(decode_box(make_box(MessageId::VisibleSimulationArea, {-1e-5f, 0, 0, 1e-5f, 4e-5f, 1e-5f})));
    EXPECT_THROW(decode_box(make_box(MessageId::VisibleSimulationArea, {0, 0, kNaN, 1, 1, 1})), ProtocolError);
    EXPECT_EQ(decode_table(make_table(MessageId::TransferFunctionA, {{0, 0, 0, 0}, {1, 1, 1, 1}})).size(), 2u);
    EXPECT_THROW(decode_table(make_table(MessageId::TransferFunctionA, {{0, 0, 0, 0}})), ProtocolError);
    EXPECT_THROW(decode_table(raw(MessageId::TransferFunctionB, std::vector<uint8_t>(33))), ProtocolError);
    EXPECT_THROW(decode_table(make_table(MessageId::TransferFunctionB, {{0, 0, 0, 0}, {1, 1, 1, 2}})), ProtocolError);
    EXPECT_THROW(decode_table(make_table(MessageId::TransferFunctionB, Table(4097, Rgba{0, 0, 0, 0}))), ProtocolError);
}

TEST(Payloads, SizesStepsAndTexts) {
    EXPECT_EQ(decode_image_size(make_image_size({1024, 768})).height, 768u);
    EXPECT_THROW(decode_image_size(make_image_size({0, 768})), ProtocolError);
    EXPECT_THROW(decode_image_size(make_image_size({8193, 768})), ProtocolError);
    EXPECT_THROW(decode_image_size(raw(MessageId::ImageSize, {1, 2, 3})), ProtocolError);
    EXPECT_THROW(decode_time_step(raw(MessageId::TimeStep, {1, 2, 3, 4})), ProtocolError);
    EXPECT_EQ(decode_text(make_text(MessageId::VisName, "lwfa-run_2.a")), "lwfa-run_2.a");
    EXPECT_THROW(decode_text(make_text(MessageId::VisName, "")), ProtocolError);
    EXPECT_THROW(decode_text(make_text(MessageId::VisName, "has space")), ProtocolError);
    EXPECT_THROW(decode_text(make_text(MessageId::VisName, std::string(129, 'a'))), ProtocolError);
    EXPECT_THROW(decode_text(make_text(MessageId::DataSourceA, "")), ProtocolError);
    EXPECT_EQ(decode_text(make_text(MessageId::DataSourceB, "")), "");
    EXPECT_THROW(decode_text(make_text(MessageId::AvailableDataSource, std::string("a\0b", 3))), ProtocolError);
    EXPECT_THROW(decode_text(make_text(MessageId::AvailableDataSource, "\xff\xfe")), ProtocolError);
    EXPECT_THROW(decode_text(make_text(MessageId::AvailableDataSource, std::string(4097, 'a'))), ProtocolError);
    EXPECT_TRUE(is_utf8("Ez \xc3\xa9t\xc3\xa9 \xe2\x82\xac"));
    EXPECT_FALSE(is_utf8("\xc0\x80"));      // overlong
    EXPECT_FALSE(is_utf8("\xed\xa0\x80"));  // surrogate
    EXPECT_FALSE(is_utf8("\xe2\x82"));      // cut short
    EXPECT_EQ(decode_text(make_error(std::string("two\nlines"))), "two lines");
}

TEST(Payloads, ErrorsAreOneLineOfUtf8WhateverThePeerSent) {
    EXPECT_EQ(one_line("a\r\nb\x7f\tc"), "a  b  c");
    EXPECT_EQ(one_line("caf\xc3\xa9 \xff\xc3"), "caf\xc3\xa9 ??");
    std::string cut = one_line(std::string(4095, 'a') + "\xe2\x82\xac");
    EXPECT_EQ(cut, std::string(4095, 'a'));  // the cut never splits a sequence
    EXPECT_TRUE(is_utf8(cut));
    // Found by fuzz_client_messages: a type holding a newline made a two-line error.
    try {
        message_from_json(json::parse(R"({"type": "Sc\neneUpdate"})"));
        FAIL() << "an unknown type was accepted";
    } catch (const ProtocolError& e) {
        EXPECT_EQ(std::string(e.what()), "message: unknown type \"Sc eneUpdate\"");
    }
}

TEST(Payloads, JsonDocuments) {
    SimState s{true, false, 42, false};
    SimState back = decode_sim_state(make_sim_state(s));
    EXPECT_TRUE(back.paused);
    EXPECT_EQ(back.step, 42u);
    EXPECT_THROW(decode_sim_state(make_json_text(MessageId::SimState, R"({"paused": 1, "png_writer": false, "step": 1, "finished": false})")), ProtocolError);
    EXPECT_THROW(decode_sim_state(make_json_text(MessageId::SimState, R"({"paused": true})")), ProtocolError);
    EXPECT_THROW(decode_json(make_json_text(MessageId::SceneUpdate, "{\"camera\": ")), ProtocolError);
    EXPECT_THROW(decode_json(make_json_text(MessageId::SceneUpdate, "[1, 2]")), ProtocolError);
    EXPECT_THROW(decode_json(make_json_text(MessageId::SceneUpdate, "{\"a\":" + std::string(100, '[') + std::string(100, ']') + "}")), ProtocolError);
    StreamSettings settings = decode_stream_settings(make_stream_settings({"jpeg", 60, 2}));
    EXPECT_EQ(settings.scale, 2);
    EXPECT_THROW(decode_stream_settings(make_json_text(MessageId::StreamSettings, R"({"format": "gif", "quality": 60, "scale": 2})")), ProtocolError);
    EXPECT_THROW(decode_stream_settings(make_json_text(MessageId::StreamSettings, R"({"format": "jpeg", "quality": 0, "scale": 2})")), ProtocolError);
    EXPECT_THROW(decode_stream_settings(make_json_text(MessageId::StreamSettings, R"({"format": "jpeg", "quality": 50, "scale": 3})")), ProtocolError);
    EXPECT_EQ(decode_image_request(make_image_request({"png", 7})).request, 7u);
}

TEST(Payloads, ImagesCheckHeaderAgainstTheFile) {
    for (const char* format : {"jpeg", "png"}) {
        Message m = test_image(64, 48, format);
        ImageView view = decode_image(m);
        EXPECT_EQ(view.header.width, 64u);
        EXPECT_EQ(view.header.format, format);
        EXPECT_EQ(view.bytes.size(), view.header.bytes);
        EXPECT_NO_THROW(validate(m, Sender::simulation));
        EXPECT_THROW(validate(m, Sender::server), ProtocolError);  // the server sends no images
    }
    Message m = test_image(64, 48, "jpeg");
    ImageView view = decode_image(m);
    json lying = view.header_json;
    lying["width"] = 65;
    EXPECT_THROW(decode_image(make_image(lying, view.bytes)), ProtocolError);
    json wrong_format = view.header_json;
    wrong_format["format"] = "png";
    EXPECT_THROW(decode_image(make_image(wrong_format, view.bytes)), ProtocolError);
    json unknown = view.header_json;
    unknown["colour"] = 1;
    EXPECT_THROW(decode_image(make_image(unknown, view.bytes)), ProtocolError);
    json nan_timing = view.header_json;
    nan_timing["timings"]["render_ms"] = -1.0;
    EXPECT_THROW(decode_image(make_image(nan_timing, view.bytes)), ProtocolError);
    std::vector<uint8_t> short_bytes(view.bytes.begin(), view.bytes.end() - 1);
    EXPECT_THROW(decode_image(make_image(view.header_json, short_bytes)), ProtocolError);  // "bytes" disagrees
    Message cut = m;
    cut.payload[0] = 0xff;  // header length past the end
    EXPECT_THROW(decode_image(cut), ProtocolError);
    EXPECT_THROW(decode_image(raw(MessageId::Image, {1, 0})), ProtocolError);
}

TEST(Payloads, ImageRangesSayHowTheyWereChosen) {
    std::vector<uint8_t> rgb = gradient(16, 8);
    std::vector<uint8_t> bytes = encode_png(rgb.data(), 16, 8);
    ImageHeader header;
    header.width = 16;
    header.height = 8;
    header.format = "png";
    SourceRange e;
    e.source = "E_magnitude";
    e.min = 0;
    e.max = 7.3e9;
    e.unit = "V/m";
    e.mode = iris::RangeMode::percentile;
    e.unit_si = 3.2e12;
    e.histogram = {5, 0, 17, 1ull << 40};
    SourceRange rho;
    rho.source = "rho";
    rho.mode = iris::RangeMode::fixed;
    header.ranges = {e, rho};
    const Message message = make_image(header, bytes);
    ImageView view = decode_image(message);  // its bytes are a view into the message
    ASSERT_EQ(view.header.ranges.size(), 2u);
    EXPECT_EQ(view.header.ranges[0].mode, iris::RangeMode::percentile);
    EXPECT_EQ(view.header.ranges[0].unit_si, 3.2e12);
    EXPECT_EQ(view.header.ranges[1].mode, iris::RangeMode::fixed);
    EXPECT_EQ(view.header.ranges[1].unit_si, 1.0);
    EXPECT_EQ(view.header_json["ranges"][0]["mode"], "percentile");
    EXPECT_EQ(view.header.ranges[0].histogram, e.histogram);
    EXPECT_TRUE(view.header.ranges[1].histogram.empty());
    EXPECT_FALSE(view.header_json["ranges"][1].contains("histogram"));  // none is sent when empty
    // Older frames without the two keys: "auto", 1.
    json old = view.header_json;
    old["ranges"][0].erase("mode");
    old["ranges"][0].erase("unit_si");
    ImageView older = decode_image(make_image(old, view.bytes));
    EXPECT_EQ(older.header.ranges[0].mode, iris::RangeMode::automatic);
    EXPECT_EQ(older.header.ranges[0].unit_si, 1.0);
    for (json bad : {json("median"), json(3)}) {
        json j = view.header_json;
        j["ranges"][0]["mode"] = bad;
        EXPECT_THROW(decode_image(make_image(j, view.bytes)), ProtocolError) << bad.dump();
    }
    for (json bad : {json(-1), json(1.5), json("3"), json::array({1, 2})}) {
        json j = view.header_json;
        j["ranges"][0]["histogram"][1] = bad;
        EXPECT_THROW(decode_image(make_image(j, view.bytes)), ProtocolError) << bad.dump();
    }
    json long_histogram = view.header_json;
    long_histogram["ranges"][0]["histogram"] = json(std::vector<int>(257, 1));
    EXPECT_THROW(decode_image(make_image(long_histogram, view.bytes)), ProtocolError);
    for (json bad : {json(0), json(-1.0), json("1")}) {
        json j = view.header_json;
        j["ranges"][0]["unit_si"] = bad;
        EXPECT_THROW(decode_image(make_image(j, view.bytes)), ProtocolError) << bad.dump();
    }
}

TEST(Payloads, ValidateChecksDirectionAndEmptiness) {
    EXPECT_NO_THROW(validate(make_empty(MessageId::SimPause), Sender::server));
    EXPECT_THROW(validate(make_empty(MessageId::SimPause), Sender::simulation), ProtocolError);
    EXPECT_THROW(validate(raw(MessageId::SimPause, {1}), Sender::server), ProtocolError);
    EXPECT_THROW(validate(make_text(MessageId::VisName, "x"), Sender::server), ProtocolError);
    EXPECT_NO_THROW(validate(make_image_size({10, 10}), Sender::server));
    EXPECT_NO_THROW(validate(make_image_size({10, 10}), Sender::simulation));
    EXPECT_THROW(validate(make_json_text(MessageId::SceneState, R"({"mode": "sideways"})"), Sender::simulation), ProtocolError);
    EXPECT_NO_THROW(validate(make_json_text(MessageId::SceneState, R"({"mode": "mip"})"), Sender::simulation));
}

TEST(JsonMessages, ClientMessagesBecomeCheckedBinary) {
    Message m = message_from_json(json::parse(R"({"type": "CameraPosition", "value": [1, 2, 3]})"));
    EXPECT_EQ(m.id, MessageId::CameraPosition);
    EXPECT_FLOAT_EQ(decode_vec3(m).z, 3);
    EXPECT_EQ(message_to_json(m), json::parse(R"({"type": "CameraPosition", "value": [1.0, 2.0, 3.0]})"));
    EXPECT_EQ(message_from_json(json::parse(R"({"type": "SimPause"})")).id, MessageId::SimPause);
    EXPECT_EQ(decode_image_request(message_from_json(json::parse(R"({"type": "RequestImage", "value": {"format": "png"}})"))).format, "png");
    EXPECT_EQ(decode_table(message_from_json(json::parse(R"({"type": "TransferFunctionA", "value": [[0,0,0,0],[1,1,1,1],[0.5,0.5,0.5,0.5]]})"))).size(), 3u);
    EXPECT_EQ(decode_image_size(message_from_json(json::parse(R"({"type": "ImageSize", "value": [800, 600]})"))).width, 800u);
    const char* bad[] = {
        R"([1])",
        R"({"value": 1})",
        R"({"type": 5})",
        R"({"type": "Teleport"})",
        R"({"type": "CameraPosition"})",
        R"({"type": "CameraPosition", "value": [1, 2]})",
        R"({"type": "CameraPosition", "value": [1, "2", 3]})",
        R"({"type": "CameraPosition", "value": [1, 2, 1e300]})",
        R"({"type": "CameraPosition", "value": [1, 2, 3], "extra": 1})",
        R"({"type": "Weighting", "value": 2})",
        R"({"type": "Weighting", "value": true})",
        R"({"type": "SimPause", "value": 1})",
        R"({"type": "ImageSize", "value": [-1, 10]})",
        R"({"type": "ImageSize", "value": [1.5, 10]})",
        R"({"type": "DataSourceA", "value": ""})",
        R"({"type": "DataSourceA", "value": 3})",
        R"({"type": "TransferFunctionA", "value": [[0,0,0,0]]})",
        R"({"type": "Clipping", "value": [0, 0, 0, 1, 1, 1.5]})",
        R"({"type": "SceneUpdate", "value": [1]})",
        R"({"type": "RequestImage", "value": {"format": "bmp"}})",
        R"({"type": "Image", "value": {}})",
        R"({"type": "ListVisualizations"})",
    };
    for (const char* text : bad) EXPECT_THROW(message_from_json(json::parse(text)), ProtocolError) << text;
}

TEST(JsonMessages, SimulationMessagesToJson) {
    EXPECT_EQ(message_to_json(make_text(MessageId::AvailableDataSource, "E_magnitude")),
              json::parse(R"({"type": "AvailableDataSource", "value": "E_magnitude"})"));
    EXPECT_EQ(message_to_json(make_error("bad")), json::parse(R"({"type": "Error", "message": "bad"})"));
    EXPECT_EQ(message_to_json(make_sim_state({false, true, 9, false}))["value"]["step"], 9);
    EXPECT_EQ(message_to_json(make_empty(MessageId::SimPlay)), json::parse(R"({"type": "SimPlay"})"));
}

TEST(ImageCodec, JpegAndPngRoundTrip) {
    std::vector<uint8_t> rgb = gradient(97, 61);
    RgbImage png = decode_rgb(encode_png(rgb.data(), 97, 61));
    EXPECT_EQ(png.width, 97);
    EXPECT_EQ(png.rgb, rgb);
    RgbImage jpeg = decode_rgb(encode_jpeg(rgb.data(), 97, 61, 95));
    ASSERT_EQ(jpeg.rgb.size(), rgb.size());
    double error = 0;
    for (size_t i = 0; i < rgb.size(); ++i) error += std::abs(int(rgb[i]) - int(jpeg.rgb[i]));
    EXPECT_LT(error / double(rgb.size()), 3.0);
    EXPECT_THROW(encode_jpeg(rgb.data(), 97, 61, 0), iris::Error);
    EXPECT_THROW(decode_rgb(std::vector<uint8_t>{0xff, 0xd8, 0, 1, 2}), iris::Error);
    EXPECT_THROW(decode_rgb(std::vector<uint8_t>{1, 2, 3}), iris::Error);
}

namespace {
size_t find_marker(const std::vector<uint8_t>& b, uint8_t marker) {
    for (size_t i = 0; i + 1 < b.size(); ++i)
        if (b[i] == 0xff && b[i + 1] == marker) return i;
    return std::string::npos;
}
// The PNG's chunks as (offset, length, type).
std::vector<std::tuple<size_t, uint32_t, std::string>> png_chunks(const std::vector<uint8_t>& b) {
    std::vector<std::tuple<size_t, uint32_t, std::string>> out;
    for (size_t i = 8; i + 12 <= b.size();) {
        uint32_t n = uint32_t(b[i]) << 24 | uint32_t(b[i + 1]) << 16 | uint32_t(b[i + 2]) << 8 | b[i + 3];
        out.emplace_back(i, n, std::string(b.begin() + long(i) + 4, b.begin() + long(i) + 8));
        i += 12 + n;
    }
    return out;
}
}  // namespace

// What the server checks of a frame before forwarding it (docs/SECURITY.md): the file's structure
// always, a whole decode with --check-frames decode.
TEST(ImageChecks, JpegStructure) {
    std::vector<uint8_t> rgb = gradient(64, 48);
    std::vector<uint8_t> good = encode_jpeg(rgb.data(), 64, 48, 80);
    EXPECT_EQ(encoded_image_problem(good, "jpeg", 64, 48), "");
    EXPECT_EQ(encoded_image_problem(good, "jpeg", 64, 48, FrameCheck::decode), "");
    EXPECT_NE(encoded_image_problem(good, "jpeg", 65, 48).find("64x48"), std::string::npos);
    EXPECT_NE(encoded_image_problem(good, "png", 64, 48), "");
    // Cut short: no end marker.
    std::vector<uint8_t> cut(good.begin(), good.end() - 2);
    EXPECT_NE(encoded_image_problem(cut, "jpeg", 64, 48).find("end"), std::string::npos);
    // Trailing bytes after the end marker.
    std::vector<uint8_t> trailing = good;
    trailing.push_back(0);
    EXPECT_NE(encoded_image_problem(trailing, "jpeg", 64, 48), "");
    // A tiny file claiming 8192 x 8192: the headers without any scan.
    size_t sos = find_marker(good, 0xda), sof = find_marker(good, 0xc0);
    ASSERT_NE(sos, std::string::npos);
    ASSERT_NE(sof, std::string::npos);
    std::vector<uint8_t> bomb(good.begin(), good.begin() + long(sos));
    bomb[sof + 5] = 0x20, bomb[sof + 6] = 0x00, bomb[sof + 7] = 0x20, bomb[sof + 8] = 0x00;  // 8192 x 8192
    bomb.push_back(0xff), bomb.push_back(0xd9);
    EXPECT_NE(encoded_image_problem(bomb, "jpeg", 8192, 8192).find("before any scan"), std::string::npos);
    // Random scan data: a 0xff followed by what is no marker.
    std::vector<uint8_t> noisy = good;
    size_t data = sos + 2 + (size_t(noisy[sos + 2]) << 8 | noisy[sos + 3]);
    for (size_t i = data; i + 2 < noisy.size(); ++i) noisy[i] = uint8_t(i * 37 + 11);
    EXPECT_NE(encoded_image_problem(noisy, "jpeg", 64, 48), "");
    // Scan data without any 0xff has the structure; only decoding finds it broken.
    std::vector<uint8_t> garbage = good;
    std::mt19937 random(5);
    for (size_t i = data; i + 2 < garbage.size(); ++i) garbage[i] = uint8_t(random() % 255);
    EXPECT_EQ(encoded_image_problem(garbage, "jpeg", 64, 48), "");
    EXPECT_NE(encoded_image_problem(garbage, "jpeg", 64, 48, FrameCheck::decode), "");
    // No quantisation tables; a segment length past the end; not a JPEG at all.
    std::vector<uint8_t> no_tables = good;
    for (size_t dqt; (dqt = find_marker(no_tables, 0xdb)) != std::string::npos;) no_tables[dqt + 1] = 0xfe;  // each DQT a comment
    EXPECT_NE(encoded_image_problem(no_tables, "jpeg", 64, 48).find("quantisation"), std::string::npos);
    std::vector<uint8_t> long_segment = good;
    long_segment[4] = 0xff;
    EXPECT_NE(encoded_image_problem(long_segment, "jpeg", 64, 48).find("past the end"), std::string::npos);
    EXPECT_NE(encoded_image_problem(std::vector<uint8_t>{1, 2, 3, 4}, "jpeg", 64, 48), "");
}

TEST(ImageChecks, PngStructure) {
    std::vector<uint8_t> rgb = gradient(64, 48);
    std::vector<uint8_t> good = encode_png(rgb.data(), 64, 48);
    EXPECT_EQ(encoded_image_problem(good, "png", 64, 48), "");
    EXPECT_EQ(encoded_image_problem(good, "png", 64, 48, FrameCheck::decode), "");
    EXPECT_NE(encoded_image_problem(good, "png", 64, 49).find("64x48"), std::string::npos);
    auto chunks = png_chunks(good);
    // Without image data: IHDR and IEND only.
    std::vector<uint8_t> empty(good.begin(), good.begin() + 8);
    for (auto& [at, n, type] : chunks)
        if (type != "IDAT") empty.insert(empty.end(), good.begin() + long(at), good.begin() + long(at + 12 + n));
    EXPECT_NE(encoded_image_problem(empty, "png", 64, 48).find("no image data"), std::string::npos);
    // A flipped bit anywhere in a chunk fails its CRC.
    std::vector<uint8_t> flipped = good;
    flipped[std::get<0>(chunks.back()) - 20] ^= 4;
    EXPECT_NE(encoded_image_problem(flipped, "png", 64, 48).find("CRC"), std::string::npos);
    // Bytes after IEND; cut before IEND; an unknown critical chunk.
    std::vector<uint8_t> trailing = good;
    trailing.push_back(0);
    EXPECT_NE(encoded_image_problem(trailing, "png", 64, 48).find("after IEND"), std::string::npos);
    std::vector<uint8_t> cut(good.begin(), good.end() - 12);
    EXPECT_NE(encoded_image_problem(cut, "png", 64, 48).find("IEND"), std::string::npos);
    // A claim of 8192 x 8192 in IHDR (with its CRC fixed up) for 64 x 48 of data: the size is the
    // frame header's, so only decoding finds the data short.
    std::vector<uint8_t> bomb = good;
    bomb[16] = 0, bomb[17] = 0, bomb[18] = 0x20, bomb[19] = 0;
    bomb[20] = 0, bomb[21] = 0, bomb[22] = 0x20, bomb[23] = 0;
    uint32_t c = 0xffffffffu;
    for (size_t i = 12; i < 12 + 17; ++i) {
        c ^= bomb[i];
        for (int k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    c ^= 0xffffffffu;
    bomb[29] = uint8_t(c >> 24), bomb[30] = uint8_t(c >> 16), bomb[31] = uint8_t(c >> 8), bomb[32] = uint8_t(c);
    EXPECT_EQ(encoded_image_problem(bomb, "png", 8192, 8192), "");
    EXPECT_NE(encoded_image_problem(bomb, "png", 8192, 8192, FrameCheck::decode), "");
}

// What the checks cost per frame, printed for docs/SECURITY.md (not asserted: a measurement).
TEST(ImageChecks, CostPerFrame) {
    const int w = 1024, h = 768;
    std::vector<uint8_t> rgb(size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            uint8_t* p = &rgb[(size_t(y) * w + x) * 3];
            p[0] = uint8_t((x * x + y) >> 4), p[1] = uint8_t(y * 3 + x / 7), p[2] = uint8_t((x ^ y) * 5);
        }
    for (const char* format : {"jpeg", "png"}) {
        std::vector<uint8_t> bytes = std::string(format) == "png" ? encode_png(rgb.data(), w, h) : encode_jpeg(rgb.data(), w, h, 85);
        for (FrameCheck check : {FrameCheck::structure, FrameCheck::decode}) {
            const int rounds = check == FrameCheck::structure ? 50 : 5;
            auto start = std::chrono::steady_clock::now();
            for (int i = 0; i < rounds; ++i) ASSERT_EQ(encoded_image_problem(bytes, format, w, h, check), "");
            double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / rounds;
            std::printf("check %s of a %dx%d %s of %zu bytes: %.3f ms\n", check == FrameCheck::structure ? "structure" : "decode",
                        w, h, format, bytes.size(), ms);
        }
    }
}

TEST(Payloads, AuthenticateCarriesTheRunAndASecretThatIsNeverQuoted) {
    Message m = make_authenticate({42, "s3cret-value"});
    Authentication a = decode_authenticate(m);
    EXPECT_EQ(a.run, 42u);
    EXPECT_EQ(a.secret, "s3cret-value");
    EXPECT_NO_THROW(validate(m, Sender::simulation));
    EXPECT_THROW(validate(m, Sender::server), ProtocolError);
    EXPECT_THROW(decode_authenticate(make_authenticate({1, ""})), ProtocolError);
    EXPECT_THROW(decode_authenticate(make_authenticate({1, std::string(kMaxSecretBytes + 1, 'a')})), ProtocolError);
    EXPECT_THROW(decode_authenticate(raw(MessageId::Authenticate, {1, 2, 3})), ProtocolError);
    try {
        decode_authenticate(make_authenticate({1, "my secret"}));
        FAIL() << "a secret with a space was taken";
    } catch (const ProtocolError& e) {
        EXPECT_EQ(std::string(e.what()).find("my secret"), std::string::npos) << e.what();
    }
    // No WebSocket form either way: the secret never reaches a browser.
    EXPECT_THROW(message_to_json(m), ProtocolError);
    EXPECT_THROW(message_from_json(json::parse(R"({"type": "Authenticate", "value": "x"})")), ProtocolError);
}

TEST(Payloads, SourceNamesAndScenesAreBoundedInBytes) {
    EXPECT_NO_THROW(decode_text(make_text(MessageId::AvailableDataSource, std::string(kMaxSourceBytes, 'a'))));
    EXPECT_THROW(decode_text(make_text(MessageId::AvailableDataSource, std::string(kMaxSourceBytes + 1, 'a'))), ProtocolError);
    EXPECT_THROW(decode_text(make_text(MessageId::DataSourceB, std::string(kMaxSourceBytes + 1, 'a'))), ProtocolError);
    std::string big = R"({"mode": "mip", "x": ")" + std::string(kMaxSceneBytes, ' ') + "\"}";
    EXPECT_THROW(validate(make_json_text(MessageId::SceneState, big), Sender::simulation), ProtocolError);
    EXPECT_THROW(validate(make_json_text(MessageId::SceneUpdate, big), Sender::server), ProtocolError);
}
