// Every payload of PROTOCOL.md §1 as the decoders of src/net take it: the first input byte picks the
// id (one past the last: an unknown id), the rest is the payload. Properties:
//  - a decoder returns a value or throws ProtocolError, nothing else (an escaping exception is a crash);
//  - a decoded value encodes back to the same payload (byte for byte for the binary ones; the same
//    JSON value, and the same decoded value, for the JSON ones);
//  - a message that validate() accepts from a side may be sent by that side, is within its limit,
//    has a WebSocket form that converts back (message_from_json) to the same message, and an Image
//    reads the same in the client's frame parser (parse_client_frame) and decodes (decode_rgb, what
//    iris-client saves) to the header's size or fails with one error.
#include <algorithm>
#include <string>

#include "core/error.h"
#include "core/scene.h"
#include "fuzz.h"
#include "net/image_codec.h"
#include "net/json_messages.h"
#include "net/payloads.h"
#include "server/client.h"

namespace {

using namespace iris;
using namespace iris::net;
using fuzz::require;
using json = nlohmann::json;

bool json_payload(MessageId id) {
    return id == MessageId::SceneUpdate || id == MessageId::SceneState || id == MessageId::SimState ||
           id == MessageId::StreamSettings || id == MessageId::RequestImage;
}

bool same_message(const Message& a, const Message& b) {
    if (a.id != b.id) return false;
    if (!json_payload(a.id)) return a.payload == b.payload;
    return json::parse(a.payload.begin(), a.payload.end()) == json::parse(b.payload.begin(), b.payload.end());
}

// Decodes `m` with the decoder of its id and checks that the value encodes back. Returns whether it decoded.
bool decode_and_encode(const Message& m) {
    using M = MessageId;
    try {
        switch (m.id) {
        case M::ImageSize: require(make_image_size(decode_image_size(m)).payload == m.payload, "ImageSize encodes back"); break;
        case M::TimeStep: require(make_time_step(decode_time_step(m)).payload == m.payload, "TimeStep encodes back"); break;
        case M::VisName:
        case M::AvailableDataSource:
        case M::DataSourceA:
        case M::DataSourceB:
        case M::VisRivURI: require(make_text(m.id, decode_text(m)).payload == m.payload, "a text encodes back"); break;
        case M::Error: {
            std::string line = decode_text(m);
            Message again = make_error(line);
            require(decode_text(again).size() <= line.size() || line.empty(), "make_error never lengthens a line");
            bool control = std::any_of(line.begin(), line.end(), [](char c) { return uint8_t(c) < 0x20 || c == 0x7f; });
            if (!control && !line.empty())
                require(again.payload == m.payload, "an Error line without control characters encodes back");
            break;
        }
        case M::CameraPosition:
        case M::CameraFocalPoint:
        case M::BackgroundColor: require(make_vec3(m.id, decode_vec3(m)).payload == m.payload, "a vector encodes back"); break;
        case M::Weighting:
        case M::IsoSurfaceValue: require(make_scalar(m.id, decode_scalar(m)).payload == m.payload, "a scalar encodes back"); break;
        case M::Clipping:
        case M::VisibleSimulationArea: require(make_box(m.id, decode_box(m)).payload == m.payload, "a box encodes back"); break;
        case M::TransferFunctionA:
        case M::TransferFunctionB: require(make_table(m.id, decode_table(m)).payload == m.payload, "a table encodes back"); break;
        case M::VisListLength: require(make_count(decode_count(m)).payload == m.payload, "a count encodes back"); break;
        case M::Authenticate: require(make_authenticate(decode_authenticate(m)).payload == m.payload, "Authenticate encodes back"); break;
        case M::SceneUpdate:
        case M::SceneState: {
            json doc = decode_json(m);
            require(decode_json(make_json(m.id, doc)) == doc, "a JSON document encodes back");
            break;
        }
        case M::SimState: {
            SimState s = decode_sim_state(m);
            require(to_json(decode_sim_state(make_sim_state(s))) == to_json(s), "SimState encodes back");
            break;
        }
        case M::StreamSettings: {
            StreamSettings s = decode_stream_settings(m);
            require(to_json(decode_stream_settings(make_stream_settings(s))) == to_json(s), "StreamSettings encodes back");
            break;
        }
        case M::RequestImage: {
            ImageRequest r = decode_image_request(m);
            ImageRequest back = decode_image_request(make_image_request(r));
            require(back.format == r.format && back.request == r.request, "RequestImage encodes back");
            break;
        }
        case M::Image: {
            ImageView v = decode_image(m);
            std::vector<uint8_t> bytes(v.bytes.begin(), v.bytes.end());
            Message encoded = make_image(v.header_json, bytes);  // the view points into it
            ImageView again = decode_image(encoded);
            require(again.header_json == v.header_json, "an Image header encodes back");
            require(std::equal(again.bytes.begin(), again.bytes.end(), bytes.begin(), bytes.end()), "an Image's bytes encode back");
            Message rebuilt = make_image(v.header, bytes);
            require(to_json(decode_image(rebuilt).header) == to_json(v.header), "an Image header's values encode back");
            // iris-client decodes the image itself: the same size, or one clear error.
            try {
                net::RgbImage rgb = decode_rgb(v.bytes);
                require(uint32_t(rgb.width) == v.header.width && uint32_t(rgb.height) == v.header.height &&
                            rgb.rgb.size() == size_t(rgb.width) * size_t(rgb.height) * 3,
                        "the decoded image has the header's size");
            } catch (const iris::Error&) {
            }
            // The browser and iris-client get the same layout over the WebSocket.
            server::ClientFrame f = server::parse_client_frame(std::string(m.payload.begin(), m.payload.end()));
            require(to_json(f.header) == to_json(v.header) && f.bytes.size() == bytes.size(), "the client reads the frame alike");
            break;
        }
        default: return true;  // the empty messages have no decoder of their own
        }
    } catch (const ProtocolError&) {
        return false;
    }
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    Message m;
    m.id = MessageId(data[0] % (kMessageIdCount + 1));
    m.payload.assign(data + 1, data + size);

    bool decoded = decode_and_encode(m);
    if (m.id == MessageId::Image) {
        try {
            server::parse_client_frame(std::string(m.payload.begin(), m.payload.end()));
        } catch (const ProtocolError&) {
        }
    }
    for (Sender from : {Sender::simulation, Sender::server}) {
        try {
            validate(m, from);
        } catch (const ProtocolError& e) {
            std::string line = e.what();
            require(std::none_of(line.begin(), line.end(), [](char c) { return uint8_t(c) < 0x20; }) &&
                        line.size() <= kMaxStringBytes && is_utf8(line),
                    "an error is one short line of UTF-8");
            continue;
        }
        require(is_known(uint32_t(m.id)) && may_send(from, m.id), "validate() takes only a message this side may send");
        require(m.payload.size() <= payload_limit(uint32_t(m.id)), "validate() takes only payloads within the limit");
        require(decoded, "validate() takes only what the message's decoder takes");
        if (m.id == MessageId::SceneState) {
            Scene scene = parse_scene(std::string(m.payload.begin(), m.payload.end()));
            std::string echo = scene_to_json(scene);
            require(scene_to_json(parse_scene(echo)) == echo, "a SceneState echoes the same");
        }
        if (m.id == MessageId::Authenticate) continue;  // the secret has no JSON form: it never reaches a browser
        json j = message_to_json(m);  // every other valid message has its JSON form
        if (m.id == MessageId::Image) continue;
        // What the server sends a browser is text it can parse back, and it converts to the same message.
        Message back = message_from_json(parse_json_object(j.dump(), "message"));
        require(same_message(back, m), "message_from_json(message_to_json(m)) is m");
    }
    return 0;
}
