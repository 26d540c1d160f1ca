#include "net/json_messages.h"

#include <cfloat>
#include <cstring>
#include <optional>
#include <cmath>

#include "net/payloads.h"

namespace iris::net {

using json = nlohmann::json;
using M = MessageId;

namespace {

[[noreturn]] void fail(const std::string& type, const std::string& why) { throw ProtocolError(type + ": " + why); }

// Numbers stay single precision on the wire: a double beyond float's range is not finite there.
float number(const json& j, const std::string& type) {
    if (!j.is_number()) fail(type, "value must hold numbers");
    double v = j.get<double>();
    if (!std::isfinite(v) || std::fabs(v) > FLT_MAX) fail(type, "value must hold finite numbers");
    return float(v);
}

std::vector<float> numbers(const json& j, size_t count, const std::string& type) {
    if (!j.is_array() || j.size() != count) fail(type, "value must be an array of " + std::to_string(count) + " numbers");
    std::vector<float> out;
    for (const json& e : j) out.push_back(number(e, type));
    return out;
}

uint32_t unsigned_number(const json& j, const std::string& type) {
    if (!j.is_number_integer() || j.get<int64_t>() < 0 || j.get<int64_t>() > int64_t(UINT32_MAX))
        fail(type, "value must hold non-negative integers");
    return j.get<uint32_t>();
}

const json& value_of(const json& j, const std::string& type) {
    if (!j.contains("value")) fail(type, "\"value\" is missing");
    return j["value"];
}

std::string text(const json& v, const std::string& type) {
    if (!v.is_string()) fail(type, "value must be a string");
    return v.get<std::string>();
}

json floats_to_json(const Message& m, size_t count) {
    json a = json::array();
    for (size_t i = 0; i < count; ++i) {
        float v;
        std::memcpy(&v, m.payload.data() + 4 * i, 4);
        a.push_back(v);
    }
    return a;
}

}  // namespace

Message message_from_json(const json& j) {
    if (!j.is_object()) throw ProtocolError("message: must be a JSON object");
    if (!j.contains("type") || !j["type"].is_string()) throw ProtocolError("message: \"type\" must name a message");
    const std::string type = j["type"].get<std::string>();
    for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "type" && it.key() != "value" && !(type == "Error" && it.key() == "message"))
            fail(type, "unknown key \"" + it.key() + "\"");
    std::optional<MessageId> id = message_id(type);
    if (!id) throw ProtocolError("message: unknown type \"" + type + "\"");
    Message m;
    switch (*id) {
    case M::ImageSize: {
        const json& v = value_of(j, type);
        if (!v.is_array() || v.size() != 2) fail(type, "value must be [width, height]");
        m = make_image_size({unsigned_number(v[0], type), unsigned_number(v[1], type)});
        break;
    }
    case M::TimeStep: {
        const json& v = value_of(j, type);
        if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0)) fail(type, "value must be a non-negative integer");
        m = make_time_step(v.get<uint64_t>());
        break;
    }
    case M::VisName:
    case M::AvailableDataSource:
    case M::DataSourceA:
    case M::DataSourceB:
    case M::VisRivURI:
        m = make_text(*id, text(value_of(j, type), type));
        break;
    case M::Error: {
        if (!j.contains("message")) fail(type, "\"message\" is missing");
        m = make_text(*id, text(j["message"], type));
        break;
    }
    case M::CameraPosition:
    case M::CameraFocalPoint:
    case M::BackgroundColor: {
        std::vector<float> v = numbers(value_of(j, type), 3, type);
        m = make_vec3(*id, {v[0], v[1], v[2]});
        break;
    }
    case M::Weighting:
    case M::IsoSurfaceValue:
        m = make_scalar(*id, number(value_of(j, type), type));
        break;
    case M::Clipping:
    case M::VisibleSimulationArea: {
        std::vector<float> v = numbers(value_of(j, type), 6, type);
        m = make_box(*id, {v[0], v[1], v[2], v[3], v[4], v[5]});
        break;
    }
    case M::TransferFunctionA:
    case M::TransferFunctionB: {
        const json& v = value_of(j, type);
        if (!v.is_array() || v.size() < kMinTableEntries || v.size() > kMaxTableEntries)
            fail(type, "value must be an array of 2…4096 [r, g, b, a] entries");
        Table table;
        for (const json& e : v) {
            std::vector<float> rgba = numbers(e, 4, type);
            table.push_back({rgba[0], rgba[1], rgba[2], rgba[3]});
        }
        m = make_table(*id, table);
        break;
    }
    case M::VisListLength:
        m = make_count(unsigned_number(value_of(j, type), type));
        break;
    case M::SceneUpdate:
    case M::SceneState:
    case M::SimState:
    case M::StreamSettings: {
        const json& v = value_of(j, type);
        if (!v.is_object()) fail(type, "value must be a JSON object");
        m = make_json(*id, v);
        break;
    }
    case M::RequestImage: {
        // A client names only the format; the server numbers the request.
        json v = j.contains("value") ? j["value"] : json::object();
        if (!v.is_object()) fail(type, "value must be a JSON object");
        if (!v.contains("request")) v["request"] = 0;
        m = make_json(*id, v);
        break;
    }
    case M::Image:
    case M::NoMessage:
    case M::ListVisualizations:
    case M::Authenticate:  // the simulation's secret never travels to or from a browser
        fail(type, "has no WebSocket form");
    default:  // the empty messages
        if (j.contains("value") && !j["value"].is_null()) fail(type, "takes no value");
        m = make_empty(*id);
    }
    // The binary decoders hold the ranges; one set of rules for both sides.
    validate(m, may_send(Sender::server, m.id) ? Sender::server : Sender::simulation);
    return m;
}

json message_to_json(const Message& m) {
    const std::string type = message_name(m.id);
    json j = {{"type", type}};
    switch (m.id) {
    case M::Image: j["value"] = decode_image(m).header_json; break;
    case M::ImageSize: {
        ImageSize s = decode_image_size(m);
        j["value"] = {s.width, s.height};
        break;
    }
    case M::TimeStep: j["value"] = decode_time_step(m); break;
    case M::Error: j["message"] = decode_text(m); break;
    case M::VisName:
    case M::AvailableDataSource:
    case M::DataSourceA:
    case M::DataSourceB:
    case M::VisRivURI: j["value"] = decode_text(m); break;
    case M::CameraPosition:
    case M::CameraFocalPoint:
    case M::BackgroundColor: decode_vec3(m); j["value"] = floats_to_json(m, 3); break;
    case M::Weighting:
    case M::IsoSurfaceValue: j["value"] = decode_scalar(m); break;
    case M::Clipping:
    case M::VisibleSimulationArea: decode_box(m); j["value"] = floats_to_json(m, 6); break;
    case M::TransferFunctionA:
    case M::TransferFunctionB: {
        json a = json::array();
        for (const Rgba& e : decode_table(m)) a.push_back({e[0], e[1], e[2], e[3]});
        j["value"] = a;
        break;
    }
    case M::VisListLength: j["value"] = decode_count(m); break;
    case M::Authenticate: throw ProtocolError(type + ": has no WebSocket form");
    case M::SceneUpdate:
    case M::SceneState:
    case M::SimState:
    case M::StreamSettings:
    case M::RequestImage: j["value"] = decode_json(m); break;
    default:
        if (!m.payload.empty()) throw ProtocolError(type + ": takes no payload");
    }
    return j;
}

}  // namespace iris::net
