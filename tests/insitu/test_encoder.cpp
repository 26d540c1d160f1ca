// Rank 0's encoder thread against a plain listener standing in for the server's socket: frames are
// encoded off the caller's thread, a waiting stream frame gives way to a newer one (counted), a
// requested frame is never dropped, and closing hands over everything still waiting.
#include <gtest/gtest.h>

#include <thread>

#include "insitu/encoder.h"
#include "net/image_codec.h"
#include "socket_peer.h"

using namespace iris;
using namespace std::chrono_literals;

namespace {

insitu::FrameEncoder::Frame frame(uint64_t step, bool requested, const char* format = "jpeg") {
    insitu::FrameEncoder::Frame f;
    f.header.step = step;
    f.header.width = 256;
    f.header.height = 128;
    f.header.format = format;
    f.header.request = requested ? uint32_t(step) : 0;
    f.requested = requested;
    f.started = std::chrono::steady_clock::now();
    f.rgb.resize(256 * 128 * 3);
    for (size_t i = 0; i < f.rgb.size(); ++i) f.rgb[i] = uint8_t(i * 7 + step);
    return f;
}

}  // namespace

TEST(FrameEncoder, NewestStreamFrameWinsRequestedFramesAllArrive) {
    test::Listener listener;
    net::SimLink::Options o;
    o.port = listener.port();
    o.frame_queue = 64;  // the link keeps all: what is dropped here is the encoder's doing
    net::SimLink link(o, [] { return std::vector<net::Message>{net::make_text(net::MessageId::VisName, "encoder")}; });
    test::Peer server(listener.accept_one());
    ASSERT_TRUE(server.valid());
    ASSERT_TRUE(server.receive(net::MessageId::VisName));
    auto deadline = std::chrono::steady_clock::now() + test::kPatience;  // a cut-off for a hang only
    while (!link.connected() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
    ASSERT_TRUE(link.connected());

    insitu::FrameEncoder encoder(link);
    const int stream = 40;
    for (int i = 0; i < stream; ++i) {
        encoder.submit(frame(uint64_t(i), false));
        if (i == 10) encoder.submit(frame(1000, true, "png"));
        if (i == 20) encoder.submit(frame(2000, true));
    }
    encoder.close();
    const uint64_t delivered = encoder.encoded();
    EXPECT_EQ(delivered + encoder.dropped(), uint64_t(stream + 2));

    bool png = false, jpeg = false, last = false;
    uint64_t previous = 0, seen = 0;
    for (uint64_t n = 0; n < delivered; ++n) {
        auto m = server.receive(net::MessageId::Image);
        ASSERT_TRUE(m) << "frame " << n << " of " << delivered;
        net::ImageView v = net::decode_image(*m);
        ++seen;
        EXPECT_EQ(v.header.bytes, v.bytes.size());
        EXPECT_GE(v.header.timings.total_ms, v.header.timings.encode_ms);
        if (v.header.step == 1000) {
            png = v.header.format == "png";
            std::vector<uint8_t> rgb = net::decode_rgb(v.bytes).rgb;
            EXPECT_EQ(rgb, frame(1000, true).rgb);  // lossless
        } else if (v.header.step == 2000) {
            jpeg = v.header.format == "jpeg";
        } else {
            EXPECT_TRUE(n == 0 || v.header.step > previous) << "stream frames keep their order";
            previous = v.header.step;
            last = v.header.step == stream - 1;
        }
    }
    EXPECT_EQ(seen, delivered);
    EXPECT_TRUE(png) << "the requested PNG arrived";
    EXPECT_TRUE(jpeg) << "the requested JPEG arrived";
    EXPECT_TRUE(last) << "the newest stream frame is never the one dropped";
}

TEST(FrameEncoder, EncodedAndDroppedFramesGiveTheirMemoryBack) {
    test::Listener listener;
    net::SimLink::Options o;
    o.port = listener.port();
    o.frame_queue = 64;
    net::SimLink link(o, [] { return std::vector<net::Message>{net::make_text(net::MessageId::VisName, "spares")}; });
    test::Peer server(listener.accept_one());
    ASSERT_TRUE(server.valid());
    ASSERT_TRUE(server.receive(net::MessageId::VisName));

    insitu::FrameEncoder encoder(link);
    EXPECT_TRUE(encoder.spare().empty()) << "nothing encoded yet";
    for (int i = 0; i < 6; ++i) encoder.submit(frame(uint64_t(i), false));
    encoder.close();
    const size_t bytes = 256 * 128 * 3;
    // At most two frames' memory is kept, whole (a frame filling it needs no allocation).
    for (int i = 0; i < 2; ++i) {
        std::vector<uint8_t> spare = encoder.spare();
        EXPECT_EQ(spare.size(), bytes) << "spare " << i;
        EXPECT_GE(spare.capacity(), bytes);
    }
    EXPECT_TRUE(encoder.spare().empty());
}
