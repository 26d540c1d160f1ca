#include "net/message.h"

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
    "SceneState", "SimState", "StreamSettings", "RequestImage", "Error"};
}  // namespace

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
