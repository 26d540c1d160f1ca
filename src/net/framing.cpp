#include "net/framing.h"

#include <cstring>

namespace iris::net {

namespace {
void put_u32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
uint32_t get_u32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
}  // namespace

void append_frame(std::vector<uint8_t>& out, MessageId id, std::span<const uint8_t> payload) {
    out.reserve(out.size() + kHeaderBytes + payload.size());
    put_u32(out, uint32_t(id));
    put_u32(out, uint32_t(payload.size()));
    out.insert(out.end(), payload.begin(), payload.end());
}

std::vector<uint8_t> encode_frame(MessageId id, std::span<const uint8_t> payload) {
    std::vector<uint8_t> out;
    append_frame(out, id, payload);
    return out;
}

void FrameDecoder::feed(const uint8_t* data, size_t size) {
    if (!fatal_error_.empty() || size == 0) return;
    // Drop what was handed out before growing, so the buffer stays at about one message.
    if (consumed_ > 0 && (consumed_ == pending_.size() || consumed_ > (1u << 16))) {
        pending_.erase(pending_.begin(), pending_.begin() + std::ptrdiff_t(consumed_));
        consumed_ = 0;
    }
    pending_.insert(pending_.end(), data, data + size);
}

FrameDecoder::Result FrameDecoder::next() {
    Result r;
    if (!fatal_error_.empty()) {
        r.status = Status::fatal;
        r.error = fatal_error_;
        return r;
    }
    size_t available = pending_.size() - consumed_;
    if (available < kHeaderBytes) return r;
    const uint8_t* head = pending_.data() + consumed_;
    uint32_t id = get_u32(head), length = get_u32(head + 4);
    if (length > limit(id)) {
        fatal_error_ = message_name(id) + ": length " + std::to_string(length) + " is over the limit of " +
                       std::to_string(limit(id)) + " bytes";
        pending_.clear();
        consumed_ = 0;
        r.status = Status::fatal;
        r.error = fatal_error_;
        return r;
    }
    if (available < kHeaderBytes + size_t(length)) {
        // Reserve once for the whole payload so that a large image arriving in small chunks
        // does not reallocate on every chunk.
        pending_.reserve(consumed_ + kHeaderBytes + length);
        return r;
    }
    consumed_ += kHeaderBytes;
    if (!is_known(id)) {
        consumed_ += length;
        r.status = Status::skipped;
        r.error = "unknown message id " + std::to_string(id) + " (" + std::to_string(length) + " bytes dropped)";
        return r;
    }
    r.status = Status::message;
    r.message.id = MessageId(id);
    r.message.payload.assign(pending_.begin() + std::ptrdiff_t(consumed_),
                             pending_.begin() + std::ptrdiff_t(consumed_ + length));
    consumed_ += length;
    return r;
}

}  // namespace iris::net
