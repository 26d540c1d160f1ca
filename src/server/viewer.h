// What a simulation needs of a client watching it: a place to put text and frames. The WebSocket
// session implements it; keeping it abstract keeps the simulation's side free of Beast.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace iris::server {

using Bytes = std::shared_ptr<const std::vector<uint8_t>>;  // one frame, shared by every viewer
using Text = std::shared_ptr<const std::string>;

class Viewer {
public:
    virtual ~Viewer() = default;
    // Each returns at once, from any thread; the session sends on its own strand.
    virtual void send_text(Text text) = 0;
    // An Error answering one of this client's messages: as send_text, but a client whose messages
    // are refused faster than Settings::refusals_per_s (after a burst) is let go.
    virtual void send_refusal(Text text) { send_text(std::move(text)); }
    // Latest frame wins: a frame not yet started is replaced by a newer one. A requested frame
    // (RequestImage) waits in a slot of its own, so it is never replaced by a stream frame.
    virtual void send_frame(Bytes frame, bool requested) = 0;
    virtual bool may_steer() const = 0;
};

}  // namespace iris::server
