#include "net/message.h"

#include <algorithm>
#include <array>

namespace iris::net {

namespace {
constexpr std::array<const char*, kMessageIdCount> kNames = {
    "NoMessage", "Image", "ImageSize", "TimeStep", "VisName", "CameraPosition", "CameraFocalPoint",
    "Weighting", "SimPlay", "SimPause", "CloseConnection", "TransferFunctionA", "TransferFunctionB",
    "Clipping", "BackgroundColor", "AvailableDataSource", "DataSourceA", "DataSourceB",
    "RequestDataSources", "ListVisualizations", "VisListLength", "VisRivURI",
    "CompositingModeAlphaBlend", "CompositingModeIsoSurface", "CompositingModeMIP",
    "VisibleSimulationArea", "IsoSurfaceValue", "PngWriterOn", "PngWriterOff", "SceneUpdate",
    "SceneState", "SimState", "StreamSettings", "RequestImage", "Error", "Authenticate"};
}  // namespace

bool is_utf8(std::string_view text) {
    size_t i = 0, n = text.size();
    auto byte = [&](size_t k) { return uint8_t(text[k]); };
    while (i < n) {
        uint8_t c = byte(i);
        if (c < 0x80) {
            ++i;
            continue;
        }
        int extra;
        uint32_t cp;
        if ((c & 0xe0) == 0xc0) extra = 1, cp = c & 0x1f;
        else if ((c & 0xf0) == 0xe0) extra = 2, cp = c & 0x0f;
        else if ((c & 0xf8) == 0xf0) extra = 3, cp = c & 0x07;
        else return false;
        if (i + size_t(extra) >= n) return false;  // the sequence runs past the end
        for (int k = 1; k <= extra; ++k) {
            uint8_t d = byte(i + k);
            if ((d & 0xc0) != 0x80) return false;
            cp = cp << 6 | (d & 0x3f);
        }
        static const uint32_t smallest[4] = {0, 0x80, 0x800, 0x10000};
        if (cp < smallest[extra] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
        i += size_t(extra) + 1;
    }
    return true;
}

std::string one_line(std::string_view text) {
    std::string out;
    out.reserve(std::min<size_t>(text.size(), kMaxStringBytes));
    for (size_t i = 0; i < text.size();) {
        uint8_t c = uint8_t(text[i]);
        size_t length = c < 0x80 ? 1 : (c & 0xe0) == 0xc0 ? 2 : (c & 0xf0) == 0xe0 ? 3 : (c & 0xf8) == 0xf0 ? 4 : 0;
        std::string_view sequence = text.substr(i, length ? length : 1);
        std::string piece;
        if (length == 1) piece = c < 0x20 || c == 0x7f ? " " : std::string(1, char(c));
        else if (length && sequence.size() == length && is_utf8(sequence)) piece = std::string(sequence);
        else piece = "?", length = 1;
        if (out.size() + piece.size() > kMaxStringBytes) break;
        out += piece;
        i += length;
    }
    return out;
}

bool is_known(uint32_t id) { return id < kMessageIdCount; }

std::string message_name(uint32_t id) {
    if (!is_known(id)) return "id " + std::to_string(id);
    return kNames[id];
}

std::optional<MessageId> message_id(std::string_view name) {
    for (uint32_t i = 0; i < kMessageIdCount; ++i)
        if (name == kNames[i]) return MessageId(i);
    return std::nullopt;
}

uint32_t payload_limit(uint32_t id) { return id == uint32_t(MessageId::Image) ? kMaxImagePayload : kMaxPayload; }

bool may_send(Sender from, MessageId id) {
    using M = MessageId;
    switch (id) {
    case M::ImageSize:
    case M::CloseConnection:
    case M::Error:
        return true;
    case M::Image:
    case M::TimeStep:
    case M::Authenticate:
    case M::VisName:
    case M::AvailableDataSource:
    case M::VisibleSimulationArea:
    case M::SceneState:
    case M::SimState:
        return from == Sender::simulation;
    case M::NoMessage:
    case M::ListVisualizations:  // UDP only
    case M::VisListLength:
    case M::VisRivURI:
        return false;
    default:
        return from == Sender::server;
    }
}

}  // namespace iris::net
