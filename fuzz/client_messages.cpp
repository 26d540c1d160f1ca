// A browser's (or iris-client's) WebSocket text message as the server takes it (PROTOCOL.md §2):
// parse_client_request, then, for steering, the check against the simulation's current scene that
// Simulation::steer makes. Properties:
//  - only ProtocolError escapes (anything else is a crash);
//  - what the server forwards is a message the server may send, that the simulation's own check
//    (validate as from the server, which SimLink runs) accepts, within the limits; a client never
//    gets StreamSettings, CloseConnection or a simulation-side message through;
//  - its JSON form converts back to the same message;
//  - a SceneUpdate that passes the server's check applies to the scene, and the result echoes.
#include <algorithm>
#include <string>

#include "core/error.h"
#include "core/scene.h"
#include "fuzz.h"
#include "net/json_messages.h"
#include "net/payloads.h"
#include "server/requests.h"

namespace {

using namespace iris;
using fuzz::require;
using json = nlohmann::json;
using net::MessageId;

// A scene as a simulation reports it in SceneState: two sources, a camera, clipping.
const Scene& current_scene() {
    static const Scene scene = parse_scene(R"({
      "image": {"width": 320, "height": 240},
      "camera": {"position": [3e-5, 2e-5, -4e-5], "focus": [1e-5, 1e-5, 1e-5], "up": [0, 1, 0], "fov_y_deg": 45},
      "background": [0, 0, 0], "mode": "alpha", "step": 0.5, "weight_a": 0.7, "iso_value": 0.5,
      "sources": [
        {"name": "E_magnitude", "range": "auto", "transfer_function": {"colormap": "red-green", "opacity": {"erf": {"slope": 5, "offset_x": 0.5, "offset_y": 0.5}}}},
        {"name": "density", "range": [0, 1e25], "transfer_function": {"table": [[0, 0, 0, 0], [1, 1, 1, 1]]}}
      ],
      "clip": {"min": [0, 0, 0], "max": [1, 1, 1], "planes": []}})");
    return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text = fuzz::text(data, size);
    server::ClientRequest r;
    try {
        r = server::parse_client_request(text);
    } catch (const net::ProtocolError& e) {
        std::string line = e.what();
        require(std::none_of(line.begin(), line.end(), [](char c) { return uint8_t(c) < 0x20; }), "an error is one line");
        require(line.size() <= net::kMaxStringBytes && net::is_utf8(line), "an error is short UTF-8");
        (void)json{{"type", "Error"}, {"message", line}}.dump();  // the reply the server sends (throws on bad UTF-8)
        return 0;
    }
    using Kind = server::ClientRequest::Kind;
    switch (r.kind) {
    case Kind::quality: require(r.quality >= 1 && r.quality <= 100, "Quality within 1…100"); return 0;
    case Kind::request_image: require(r.format == "png" || r.format == "jpeg", "RequestImage names png or jpeg"); return 0;
    case Kind::ignore: require(r.message.id == MessageId::Error, "only a client's Error is ignored"); return 0;
    case Kind::steer: break;
    }
    const net::Message& m = r.message;
    require(net::may_send(net::Sender::server, m.id), "a client steers only with messages the server sends");
    require(m.id != MessageId::StreamSettings && m.id != MessageId::CloseConnection && m.id != MessageId::RequestImage &&
                m.id != MessageId::Error,
            "a client cannot send StreamSettings, CloseConnection, or pass RequestImage and Error as steering");
    require(m.payload.size() <= net::kMaxPayload, "a forwarded message is within the limit");
    try {
        net::validate(m, net::Sender::server);  // what the simulation's link checks on arrival
    } catch (const net::ProtocolError&) {
        require(false, "the simulation accepts what the server forwards");
    }
    net::Message back = net::message_from_json(net::parse_json_object(net::message_to_json(m).dump(), "message"));
    if (m.id == MessageId::SceneUpdate)
        require(json::parse(back.payload.begin(), back.payload.end()) == json::parse(m.payload.begin(), m.payload.end()),
                "a SceneUpdate's JSON form converts back");
    else
        require(back.id == m.id && back.payload == m.payload, "the JSON form converts back to the same message");

    try {
        server::check_against_scene(current_scene(), m);
    } catch (const net::ProtocolError&) {
        return 0;
    }
    if (m.id == MessageId::SceneUpdate) {
        Scene scene = current_scene();
        try {
            apply_scene_update(scene, std::string(m.payload.begin(), m.payload.end()));
        } catch (const Error&) {
            require(false, "an update the server let through applies");
        }
        std::string echo = scene_to_json(scene);
        require(scene_to_json(parse_scene(echo)) == echo, "the updated scene echoes the same");
        require(scene.width <= int(net::kMaxImageSide) && scene.height <= int(net::kMaxImageSide),
                "a forwarded scene streams frames within ImageSize's limit");
    }
    return 0;
}
