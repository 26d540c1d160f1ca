#include "server/requests.h"

#include <nlohmann/json.hpp>

#include "net/json_messages.h"
#include "net/payloads.h"

namespace iris::server {

using json = nlohmann::json;
using net::MessageId;

namespace {

ClientRequest quality_request(const json& j) {
    const json& v = j.contains("value") ? j["value"] : json();
    if (!v.is_object() || !v.contains("quality") || !v["quality"].is_number_integer() || v["quality"].get<int64_t>() < 1 ||
        v["quality"].get<int64_t>() > 100)
        throw net::ProtocolError("Quality: value must be {\"quality\": 1…100, \"adaptive\": true|false}");
    for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "type" && it.key() != "value") throw net::ProtocolError("Quality: unknown key \"" + it.key() + "\"");
    for (auto it = v.begin(); it != v.end(); ++it)
        if (it.key() != "quality" && it.key() != "adaptive") throw net::ProtocolError("Quality: unknown key \"" + it.key() + "\"");
    ClientRequest r;
    r.kind = ClientRequest::Kind::quality;
    r.quality = int(v["quality"].get<int64_t>());
    if (v.contains("adaptive")) {
        if (!v["adaptive"].is_boolean()) throw net::ProtocolError("Quality: \"adaptive\" must be true or false");
        r.adaptive = v["adaptive"].get<bool>();
    }
    return r;
}

}  // namespace

ClientRequest parse_client_request(std::string_view text) {
    json j = net::parse_json_object(text, "message");
    if (!j.contains("type") || !j["type"].is_string()) throw net::ProtocolError("message: \"type\" must name a message");
    const std::string type = j["type"].get<std::string>();
    if (type == "Quality") return quality_request(j);
    ClientRequest r;
    r.message = net::message_from_json(j);
    if (r.message.id == MessageId::Error) {
        r.kind = ClientRequest::Kind::ignore;
        return r;
    }
    if (r.message.id == MessageId::RequestImage) {
        r.kind = ClientRequest::Kind::request_image;
        r.format = net::decode_image_request(r.message).format;
        return r;
    }
    MessageId id = r.message.id;
    if (!net::may_send(net::Sender::server, id) || id == MessageId::StreamSettings || id == MessageId::CloseConnection)
        throw net::ProtocolError(type + ": not a message a client may send");
    r.kind = ClientRequest::Kind::steer;
    return r;
}

void check_against_scene(const Scene& current, const net::Message& m) {
    if (m.id != MessageId::SceneUpdate) return;
    Scene copy = current;
    try {
        apply_scene_update(copy, std::string(m.payload.begin(), m.payload.end()));
    } catch (const iris::Error& e) {
        throw net::ProtocolError(std::string("SceneUpdate: ") + e.what());
    }
    // As the simulation refuses it (insitu/steering.cpp): iris-render's larger images never stream.
    if (copy.width > int(net::kMaxImageSide) || copy.height > int(net::kMaxImageSide))
        throw net::ProtocolError("SceneUpdate: image: a streamed frame is at most " + std::to_string(net::kMaxImageSide) +
                                 " pixels a side");
}

}  // namespace iris::server
