// The WebSocket form of the §1 messages (PROTOCOL.md §2): one JSON object
// {"type": NAME, "value": ...} per message, converted to and from the binary Message so that the
// same decoders check both sides.
#pragma once

#include <nlohmann/json.hpp>

#include "net/message.h"

namespace iris::net {

// The binary message a client's JSON names. Checks the shape and the value with the §1 decoders
// (as a message the server sends on to the simulation, or, for sim-side names, as one the
// simulation would send). Image, and messages that exist only on UDP, have no JSON form.
// Throws ProtocolError with one line.
Message message_from_json(const nlohmann::json& j);

// {"type": NAME, "value": ...} for a valid message ({"type": "Error", "message": ...} for Error;
// no "value" for empty messages). For an Image, the value is its header. Throws ProtocolError
// when the payload does not decode.
nlohmann::json message_to_json(const Message& m);

}  // namespace iris::net
