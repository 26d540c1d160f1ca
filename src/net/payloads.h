// Payloads of every message of docs/PROTOCOL.md §1: encoders that build a Message and decoders
// that check size, range and finiteness before anything reads a value. A decoder throws
// ProtocolError with one line naming the message and what is wrong with it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scene.h"
#include "core/vec.h"
#include "net/message.h"

namespace iris::net {

using Box = std::array<float, 6>;        // min_x, min_y, min_z, max_x, max_y, max_z
using Rgba = std::array<float, 4>;
using Table = std::vector<Rgba>;         // TransferFunctionA/B: a "table" of docs/SCENE.md

struct ImageSize {
    uint32_t width = 0, height = 0;
};

struct SimState {
    bool paused = false;
    bool png_writer = false;
    uint64_t step = 0;
    bool finished = false;
};

// How the simulation encodes frames (server -> sim).
struct StreamSettings {
    std::string format = "jpeg";  // "jpeg" | "png"
    int quality = 85;             // 1..100, JPEG only
    int scale = 1;                // 1 | 2 | 4: render at 1/scale resolution (preview)
};

// One frame now, in this format, its header carrying `request`.
struct ImageRequest {
    std::string format = "png";
    uint32_t request = 0;
};

struct FrameTimings {
    double render_ms = 0, composite_ms = 0, encode_ms = 0, total_ms = 0;
};

// The range a source's values were mapped to [0, 1] with for this frame (after its expression),
// in `unit` (SI) when the expression keeps the field's unit, else in the simulation's own units
// (`unit` empty). min == max: the source is that value everywhere (clients say so).
struct SourceRange {
    std::string source;
    double min = 0, max = 0;
    std::string unit;
    RangeMode mode = RangeMode::automatic;  // how the range was chosen ("mode")
    double unit_si = 1;                     // min and max are the data's values times this ("unit_si")
    std::vector<uint64_t> histogram;        // cells in [min, max] by equal bins ("histogram"; may be empty)
};
constexpr size_t kMaxHistogramBins = 256;
constexpr size_t kMaxUnitBytes = 16;

// Authenticate (sim -> server, before VisName): the run this connection belongs to (random, made
// once per run: a reconnect of the same run takes its name back) and the simulation secret.
struct Authentication {
    uint64_t run = 0;
    std::string secret;
};

// The JSON header in front of an Image's encoded bytes (PROTOCOL.md "The Image header").
struct ImageHeader {
    uint64_t step = 0;
    double time_s = 0;
    uint32_t width = 0, height = 0;  // of the encoded image
    std::string format = "jpeg";
    int quality = 85;
    int scale = 1;
    uint64_t applied = 0;   // server -> sim messages taken in on this connection so far
    uint32_t request = 0;   // the RequestImage this frame answers, 0 for none
    FrameTimings timings;
    uint64_t bytes = 0;     // of the encoded image
    uint64_t dropped = 0;   // frames the sending thread dropped so far
    std::vector<SourceRange> ranges;  // one per source of the frame's scene, in order (at most 2)
};

// A decoded Image: the header as values and as the JSON it came in (which may carry more keys,
// e.g. "fps" added by the server), and the encoded bytes inside the message's payload.
struct ImageView {
    ImageHeader header;
    nlohmann::json header_json;
    std::span<const uint8_t> bytes;
};

// --- encoders -----------------------------------------------------------------------------------
Message make_empty(MessageId id);
Message make_image_size(ImageSize size);                    // ImageSize
Message make_time_step(uint64_t step);                      // TimeStep
Message make_text(MessageId id, std::string_view text);     // VisName, AvailableDataSource, DataSourceA/B, VisRivURI
Message make_error(std::string_view line);                  // Error: one line, cut to the string limit
Message make_vec3(MessageId id, Vec3 v);                    // CameraPosition, CameraFocalPoint, BackgroundColor
Message make_scalar(MessageId id, float v);                 // Weighting, IsoSurfaceValue
Message make_box(MessageId id, const Box& box);             // Clipping, VisibleSimulationArea
Message make_table(MessageId id, const Table& table);       // TransferFunctionA/B
Message make_count(uint32_t count);                         // VisListLength
Message make_json(MessageId id, const nlohmann::json& doc); // SceneUpdate, SceneState, SimState, StreamSettings, RequestImage
Message make_json_text(MessageId id, std::string_view json_text);
Message make_sim_state(const SimState& state);
Message make_stream_settings(const StreamSettings& settings);
Message make_image_request(const ImageRequest& request);
Message make_authenticate(const Authentication& authentication);
Message make_image(const ImageHeader& header, std::span<const uint8_t> encoded);
// As make_image, for a header already in JSON (the server forwards the simulation's header with
// keys added).
Message make_image(const nlohmann::json& header, std::span<const uint8_t> encoded);

nlohmann::json to_json(const ImageHeader& header);
nlohmann::json to_json(const SimState& state);
nlohmann::json to_json(const StreamSettings& settings);

// --- decoders (each checks that `m.id` is one it reads) ------------------------------------------
ImageSize decode_image_size(const Message& m);
uint64_t decode_time_step(const Message& m);
// The rules of the id: VisName 1..128 of [A-Za-z0-9._-]; AvailableDataSource and DataSourceA
// non-empty; DataSourceB may be empty; all at most 4096 bytes of UTF-8 without NUL.
std::string decode_text(const Message& m);
Vec3 decode_vec3(const Message& m);   // finite; BackgroundColor each in [0, 1]
float decode_scalar(const Message& m);  // in [0, 1]
Box decode_box(const Message& m);       // finite, min <= max; Clipping in [0, 1]
Table decode_table(const Message& m);
uint32_t decode_count(const Message& m);
Authentication decode_authenticate(const Message& m);  // a secret as secret_problem() allows; never quoted
nlohmann::json decode_json(const Message& m);  // one JSON object
SimState decode_sim_state(const Message& m);
StreamSettings decode_stream_settings(const Message& m);
ImageRequest decode_image_request(const Message& m);
ImageView decode_image(const Message& m);
// JSON forms shared with the WebSocket side (the same checks, on a JSON value).
SimState sim_state_from_json(const nlohmann::json& j);
StreamSettings stream_settings_from_json(const nlohmann::json& j);
ImageHeader image_header_from_json(const nlohmann::json& j);
ImageRequest image_request_from_json(const nlohmann::json& j);
// Parses untrusted JSON text: at most 64 levels deep, one object. `what` names it in the error.
nlohmann::json parse_json_object(std::string_view text, const std::string& what);

// The whole check of a message arriving from `from`: the id may come from that side, and its
// payload decodes (SceneState is also parsed as a whole scene, docs/SCENE.md; SceneUpdate is checked
// as JSON here and against the current scene where that is known). Throws ProtocolError.
void validate(const Message& m, Sender from);

}  // namespace iris::net
