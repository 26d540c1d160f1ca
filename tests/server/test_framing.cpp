// The stream decoder: whole messages out of arbitrary chunks, limits checked before buffering.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "net/framing.h"
#include "net/payloads.h"

using namespace iris::net;

namespace {
std::vector<uint8_t> header(uint32_t id, uint32_t length) {
    std::vector<uint8_t> h(8);
    std::memcpy(h.data(), &id, 4);
    std::memcpy(h.data() + 4, &length, 4);
    return h;
}
}  // namespace

TEST(Framing, EncodesLittleEndianHeader) {
    std::vector<uint8_t> bytes = encode_frame(make_image_size({640, 480}));
    ASSERT_EQ(bytes.size(), 16u);
    EXPECT_EQ(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 8), header(2, 8));
    EXPECT_EQ(bytes[8], 640 & 0xff);
    EXPECT_EQ(bytes[9], 640 >> 8);
}

TEST(Framing, DecodesMessagesSplitAtEveryByte) {
    std::vector<uint8_t> stream;
    append_frame(stream, MessageId::VisName, make_text(MessageId::VisName, "lwfa").payload);
    append_frame(stream, MessageId::SimPause, {});
    append_frame(stream, MessageId::TimeStep, make_time_step(1234567890123ull).payload);
    FrameDecoder decoder;
    std::vector<Message> got;
    for (uint8_t byte : stream) {
        decoder.feed(&byte, 1);
        for (auto r = decoder.next(); r.status != FrameDecoder::Status::need_more; r = decoder.next()) {
            ASSERT_EQ(r.status, FrameDecoder::Status::message);
            got.push_back(r.message);
        }
    }
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(decode_text(got[0]), "lwfa");
    EXPECT_EQ(got[1].id, MessageId::SimPause);
    EXPECT_TRUE(got[1].payload.empty());
    EXPECT_EQ(decode_time_step(got[2]), 1234567890123ull);
    EXPECT_EQ(decoder.buffered(), 0u);
}

TEST(Framing, DecodesRandomChunks) {
    std::mt19937 random(7);
    std::vector<uint8_t> stream;
    for (int i = 0; i < 200; ++i) {
        std::vector<uint8_t> payload(random() % 3000);
        for (auto& b : payload) b = uint8_t(random());
        append_frame(stream, MessageId::SceneUpdate, payload);
    }
    FrameDecoder decoder;
    int count = 0;
    for (size_t at = 0; at < stream.size();) {
        size_t n = std::min<size_t>(stream.size() - at, 1 + random() % 5000);
        decoder.feed(stream.data() + at, n);
        at += n;
        while (decoder.next().status == FrameDecoder::Status::message) ++count;
    }
    EXPECT_EQ(count, 200);
}

TEST(Framing, SkipsUnknownIdWholeAndGoesOn) {
    std::vector<uint8_t> stream = header(999, 5);
    std::vector<uint8_t> body{1, 2, 3, 4, 5};
    stream.insert(stream.end(), body.begin(), body.end());
    append_frame(stream, MessageId::SimPlay, {});
    FrameDecoder decoder;
    decoder.feed(stream);
    auto r = decoder.next();
    EXPECT_EQ(r.status, FrameDecoder::Status::skipped);
    EXPECT_NE(r.error.find("999"), std::string::npos);
    r = decoder.next();
    ASSERT_EQ(r.status, FrameDecoder::Status::message);
    EXPECT_EQ(r.message.id, MessageId::SimPlay);
}

TEST(Framing, HugeLengthIsFatalBeforeBuffering) {
    FrameDecoder decoder;
    decoder.feed(header(uint32_t(MessageId::SceneUpdate), kMaxPayload + 1));
    auto r = decoder.next();
    EXPECT_EQ(r.status, FrameDecoder::Status::fatal);
    EXPECT_NE(r.error.find("over the limit"), std::string::npos);
    std::vector<uint8_t> more(1000, 0);
    decoder.feed(more);
    EXPECT_EQ(decoder.buffered(), 0u);
    EXPECT_EQ(decoder.next().status, FrameDecoder::Status::fatal);
}

TEST(Framing, ImageMayBeLargerThanOtherMessages) {
    FrameDecoder decoder;
    decoder.feed(header(uint32_t(MessageId::Image), kMaxPayload + 1));
    EXPECT_EQ(decoder.next().status, FrameDecoder::Status::need_more);
    FrameDecoder other;
    other.feed(header(uint32_t(MessageId::Image), kMaxImagePayload + 1));
    EXPECT_EQ(other.next().status, FrameDecoder::Status::fatal);
    FrameDecoder unknown;
    unknown.feed(header(77, 0xffffffffu));
    EXPECT_EQ(unknown.next().status, FrameDecoder::Status::fatal);
}

TEST(Framing, LimitBelowTheProtocolsIsFatalBeforeBuffering) {
    FrameDecoder decoder;
    decoder.set_limit(kMaxPayload);
    decoder.feed(header(uint32_t(MessageId::Image), kMaxPayload));
    EXPECT_EQ(decoder.next().status, FrameDecoder::Status::need_more);  // at the ceiling: waits
    FrameDecoder small;
    small.set_limit(kMaxPayload);
    small.feed(header(uint32_t(MessageId::Image), kMaxPayload + 1));
    auto r = small.next();
    EXPECT_EQ(r.status, FrameDecoder::Status::fatal);
    EXPECT_NE(r.error.find("over the limit of 1048576"), std::string::npos) << r.error;
    // Raised again, an image of the protocol's size is taken.
    FrameDecoder raised;
    raised.set_limit(kMaxPayload);
    raised.set_limit(kMaxImagePayload);
    raised.feed(header(uint32_t(MessageId::Image), kMaxPayload + 1));
    EXPECT_EQ(raised.next().status, FrameDecoder::Status::need_more);
}

TEST(Framing, TruncatedFrameWaits) {
    std::vector<uint8_t> stream = encode_frame(make_vec3(MessageId::CameraPosition, {1, 2, 3}));
    FrameDecoder decoder;
    decoder.feed(stream.data(), stream.size() - 1);
    EXPECT_EQ(decoder.next().status, FrameDecoder::Status::need_more);
    decoder.feed(stream.data() + stream.size() - 1, 1);
    EXPECT_EQ(decoder.next().status, FrameDecoder::Status::message);
}
