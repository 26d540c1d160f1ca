// What a client's WebSocket text message asks of the server (PROTOCOL.md §2), checked in full
// before anything acts on it. Pure: the viewer session and the fuzz target drive the same code.
#pragma once

#include <string>
#include <string_view>

#include "core/scene.h"
#include "net/message.h"

namespace iris::server {

struct ClientRequest {
    enum class Kind {
        steer,          // `message` goes on to the simulation (the token is checked there)
        request_image,  // one frame in `format`, for this client only
        quality,        // `quality`, `adaptive`
        ignore,         // a client's Error: never answered (answering could echo)
    };
    Kind kind = Kind::ignore;
    net::Message message;
    std::string format;
    int quality = 85;
    bool adaptive = true;
};

// Parses and checks one text message: JSON (nesting limited), a known type a client may send,
// and a value the §1 decoders accept. Throws net::ProtocolError with one line.
ClientRequest parse_client_request(std::string_view text);

// A SceneUpdate checked with the scene's own rules (docs/SCENE.md) against the simulation's current
// scene, all or nothing; other messages pass. Throws net::ProtocolError naming the key.
void check_against_scene(const Scene& current, const net::Message& message);

}  // namespace iris::server
