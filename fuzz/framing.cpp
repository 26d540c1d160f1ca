// The sim <-> server stream (PROTOCOL.md §1) as FrameDecoder takes it: bytes in chunks of any size.
// The first 4 input bytes choose the chunk sizes and the decoder's ceiling; the rest is the stream.
// Properties: the events equal those of a plain model of the framing (message, skipped, fatal,
// need_more, in order, with the very payload bytes), whatever the chunking; the decoder holds no
// more than it was given and not yet handed out; no payload over its limit is ever buffered or
// handed out; after fatal everything is fatal.
#include <algorithm>
#include <cstring>
#include <vector>

#include "fuzz.h"
#include "net/framing.h"

namespace {

using namespace iris::net;

struct Event {
    FrameDecoder::Status status;
    uint32_t id = 0;
    std::vector<uint8_t> payload;
};

uint32_t u32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }

// What the stream must decode to, written from PROTOCOL.md §1 alone. Stops at the first
// incomplete or fatal frame; `whole` is how many bytes its messages and skips cover.
std::vector<Event> model(const std::vector<uint8_t>& stream, uint32_t ceiling, size_t& whole) {
    std::vector<Event> events;
    size_t at = 0;
    for (;;) {
        if (stream.size() - at < kHeaderBytes) break;
        uint32_t id = u32(&stream[at]), length = u32(&stream[at + 4]);
        uint32_t limit = id == uint32_t(MessageId::Image) ? kMaxImagePayload : kMaxPayload;
        if (ceiling < limit) limit = ceiling;
        if (length > limit) {
            events.push_back({FrameDecoder::Status::fatal, id, {}});
            break;
        }
        if (stream.size() - at - kHeaderBytes < length) break;
        const uint8_t* payload = &stream[at + kHeaderBytes];
        if (id < kMessageIdCount) events.push_back({FrameDecoder::Status::message, id, std::vector<uint8_t>(payload, payload + length)});
        else events.push_back({FrameDecoder::Status::skipped, id, {}});
        at += kHeaderBytes + length;
    }
    whole = at;
    return events;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using iris::fuzz::require;
    if (size < 4) return 0;
    uint32_t seed = u32(data);
    // Low two bits: the ceiling (the protocol's own, or the 1 MiB a server keeps for an unnamed peer,
    // or a small one so that the fuzzer reaches it); the rest: the chunk sizes.
    static const uint32_t ceilings[4] = {kMaxImagePayload, kMaxPayload, 64, 0};
    uint32_t ceiling = ceilings[seed & 3];
    std::vector<uint8_t> stream(data + 4, data + size);

    size_t whole = 0;
    std::vector<Event> expected = model(stream, ceiling, whole);
    bool fatal = !expected.empty() && expected.back().status == FrameDecoder::Status::fatal;

    FrameDecoder decoder;
    if (ceiling != kMaxImagePayload) decoder.set_limit(ceiling);
    std::vector<Event> got;
    uint32_t random = seed | 1;
    size_t fed = 0, handed_out = 0;
    while (fed < stream.size() || fed == 0) {
        random = random * 1103515245u + 12345u;
        size_t chunk = 1 + (random >> 16) % 97;
        if ((random >> 8) % 8 == 0) chunk = stream.size();  // now and then the rest at once
        chunk = std::min(chunk, stream.size() - fed);
        decoder.feed(stream.data() + fed, chunk);
        fed += chunk;
        for (;;) {
            FrameDecoder::Result r = decoder.next();
            if (r.status == FrameDecoder::Status::need_more) break;
            require(!r.error.empty() || r.status == FrameDecoder::Status::message, "a skip or a fatal end says why");
            Event e{r.status, uint32_t(r.message.id), std::move(r.message.payload)};
            if (r.status == FrameDecoder::Status::message) {
                require(e.payload.size() <= decoder.limit(e.id), "no payload over its limit is handed out");
                handed_out += kHeaderBytes + e.payload.size();
            } else if (r.status == FrameDecoder::Status::skipped) {
                handed_out += kHeaderBytes + u32(&stream[handed_out + 4]);
            }
            got.push_back(std::move(e));
            if (r.status == FrameDecoder::Status::fatal) break;
            require(got.size() <= expected.size(), "no more events than the stream holds");
        }
        if (!got.empty() && got.back().status == FrameDecoder::Status::fatal) break;
        require(decoder.buffered() == fed - handed_out, "the decoder holds exactly what it was given and has not handed out");
        if (stream.empty()) break;
    }

    require(got.size() == expected.size(), "as many events as the model");
    size_t at = 0;
    for (size_t i = 0; i < got.size(); ++i) {
        require(got[i].status == expected[i].status, "the same kind of event as the model");
        if (got[i].status == FrameDecoder::Status::message) {
            require(got[i].id == expected[i].id, "the same id as the model");
            require(got[i].payload == expected[i].payload, "the very payload bytes of the stream");
            // Encoding it again gives back the bytes it came from.
            std::vector<uint8_t> again = encode_frame(MessageId(got[i].id), got[i].payload);
            require(std::equal(again.begin(), again.end(), stream.begin() + std::ptrdiff_t(at)), "encode_frame(decoded) is the frame's bytes");
            at += again.size();
        } else if (got[i].status == FrameDecoder::Status::skipped) {
            at += kHeaderBytes + u32(&stream[at + 4]);
        }
    }
    if (fatal) {
        require(decoder.buffered() == 0, "nothing is kept after a fatal length");
        decoder.feed(data, size);
        require(decoder.buffered() == 0 && decoder.next().status == FrameDecoder::Status::fatal, "fatal stays fatal");
    } else {
        require(handed_out == whole, "every whole frame was handed out");
    }
    return 0;
}
