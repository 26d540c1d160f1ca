// The sim <-> server messages of docs/PROTOCOL.md §1: ids (the thesis's appendix A names, in its
// order), size limits, and the one value every layer passes around.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace iris::net {

enum class MessageId : uint32_t {
    NoMessage = 0,
    Image = 1,
    ImageSize = 2,
    TimeStep = 3,
    VisName = 4,
    CameraPosition = 5,
    CameraFocalPoint = 6,
    Weighting = 7,
    SimPlay = 8,
    SimPause = 9,
    CloseConnection = 10,
    TransferFunctionA = 11,
    TransferFunctionB = 12,
    Clipping = 13,
    BackgroundColor = 14,
    AvailableDataSource = 15,
    DataSourceA = 16,
    DataSourceB = 17,
    RequestDataSources = 18,
    ListVisualizations = 19,
    VisListLength = 20,
    VisRivURI = 21,
    CompositingModeAlphaBlend = 22,
    CompositingModeIsoSurface = 23,
    CompositingModeMIP = 24,
    VisibleSimulationArea = 25,
    IsoSurfaceValue = 26,
    PngWriterOn = 27,
    PngWriterOff = 28,
    SceneUpdate = 29,
    SceneState = 30,
    SimState = 31,
    StreamSettings = 32,
    RequestImage = 33,
    Error = 34,
    Authenticate = 35,  // Iris's addition: the simulation's secret, before VisName
};

constexpr uint32_t kMessageIdCount = 36;
constexpr uint32_t kHeaderBytes = 8;                    // u32 id, u32 length
constexpr uint32_t kMaxImagePayload = 64u << 20;        // Image
constexpr uint32_t kMaxPayload = 1u << 20;              // every other message
constexpr uint32_t kMaxStringBytes = 4096;              // `string` payloads
constexpr uint32_t kMaxNameBytes = 128;                 // VisName
constexpr uint32_t kMaxSourceBytes = 128;               // a source's name (AvailableDataSource, DataSourceA/B)
constexpr uint32_t kMaxSecretBytes = 256;               // the secret of Authenticate, a token
constexpr uint32_t kMaxSceneBytes = 512u << 10;         // SceneState, and a client's SceneUpdate
constexpr uint32_t kMaxUnauthenticatedPayload = 4096;   // any payload before Authenticate and VisName
constexpr uint32_t kMaxImageSide = 8192;                // ImageSize width and height
constexpr uint32_t kMinTableEntries = 2, kMaxTableEntries = 4096;

// Which side sends a message; a message arriving from the wrong side is a protocol error.
enum class Sender { simulation, server };

struct Message {
    MessageId id = MessageId::NoMessage;
    std::vector<uint8_t> payload;
};

// Whether text is valid UTF-8 (no overlong forms, no surrogates).
bool is_utf8(std::string_view text);
// `text` made one line of valid UTF-8 of at most kMaxStringBytes: control characters become
// spaces and invalid bytes '?'. Error lines often quote what a peer sent (a key, a type); they go
// to logs, to the other side and into JSON, none of which may be broken by it.
std::string one_line(std::string_view text);

// What is wrong with a message from outside, as one line. The connection may go on.
struct ProtocolError : iris::Error {
    explicit ProtocolError(const std::string& what) : iris::Error(one_line(what)) {}
};

bool is_known(uint32_t id);
// The thesis's name ("CameraPosition"); "id N" for an unknown id.
std::string message_name(uint32_t id);
inline std::string message_name(MessageId id) { return message_name(uint32_t(id)); }
std::optional<MessageId> message_id(std::string_view name);
// The largest payload a message with this id may carry (unknown ids: the general limit).
uint32_t payload_limit(uint32_t id);
// Whether `from` may send this message on the TCP link (ImageSize, CloseConnection, Error: both).
bool may_send(Sender from, MessageId id);

}  // namespace iris::net
