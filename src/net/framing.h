// Framing on the sim <-> server TCP stream: `u32 id, u32 length, payload`, little-endian.
// The decoder takes bytes as they arrive in any chunks and hands out whole messages; it checks
// the id and the length against the limits before it buffers a single payload byte.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "net/message.h"

namespace iris::net {

// Appends one framed message to `out` (a send buffer may carry several).
void append_frame(std::vector<uint8_t>& out, MessageId id, std::span<const uint8_t> payload);
std::vector<uint8_t> encode_frame(MessageId id, std::span<const uint8_t> payload = {});
inline std::vector<uint8_t> encode_frame(const Message& m) { return encode_frame(m.id, m.payload); }

class FrameDecoder {
public:
    enum class Status {
        need_more,  // all bytes taken; no whole message yet
        message,    // `message` holds the next one
        skipped,    // a message with an unknown id was dropped whole; `error` says which
        fatal,      // the length is over the limit: the stream cannot be trusted past this point
    };
    struct Result {
        Status status = Status::need_more;
        Message message;
        std::string error;
    };

    // Hands the decoder more bytes (copied; the caller's buffer may be reused).
    void feed(const uint8_t* data, size_t size);
    void feed(std::span<const uint8_t> bytes) { feed(bytes.data(), bytes.size()); }
    // The next event. After `fatal` every further call returns `fatal` again.
    Result next();
    // Bytes buffered but not yet handed out (at most one payload plus what follows it).
    size_t buffered() const { return pending_.size() - consumed_; }
    // A ceiling below the protocol's limits: a payload over min(max, payload_limit(id)) is fatal.
    // The server holds a connection that has not named itself to small messages (so that
    // unknown peers cannot make it buffer images), and the simulation takes no image at all.
    void set_limit(uint32_t max) { limit_ = max; }
    uint32_t limit(uint32_t id) const { return payload_limit(id) < limit_ ? payload_limit(id) : limit_; }

private:
    std::vector<uint8_t> pending_;
    size_t consumed_ = 0;
    std::string fatal_error_;
    uint32_t limit_ = kMaxImagePayload;
};

}  // namespace iris::net
