// The simulation's side: bytes from the server as the plugin's link takes them (FrameDecoder with
// the link's 1 MiB ceiling, validate as sent by the server), each valid message then applied to the
// view state in order (insitu::apply_message, what every rank runs). Properties:
//  - a refused message changes nothing (all or nothing), an applied one that changes the scene
//    says so (or the frame would not be rendered again);
//  - the scene always has one or two sources, all of them fields the simulation offers, and echoes
//    (scene_to_json) to one that parses to the same echo.
#include <algorithm>
#include <string>

#include "core/scene.h"
#include "fuzz.h"
#include "insitu/steering.h"
#include "net/framing.h"
#include "net/payloads.h"

namespace {

using namespace iris;
using fuzz::require;

struct Snapshot {
    std::string scene;
    bool paused, png_writer;
    std::string stream;
    uint32_t request;
    std::string request_format;
    bool operator==(const Snapshot&) const = default;
};

Snapshot snapshot(const insitu::ViewState& s) {
    return {scene_to_json(s.scene), s.paused, s.png_writer, net::to_json(s.stream).dump(), s.image_request, s.image_request_format};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::vector<std::string> offered = {"E_magnitude", "B_magnitude", "density", "J_x"};
    insitu::ViewState state;
    state.scene = insitu::initial_scene("E_magnitude", 64, 48, {16, 32, 16}, {1e-6f, 1e-6f, 2e-6f});

    net::FrameDecoder decoder;
    decoder.set_limit(net::kMaxPayload);  // as the simulation's link
    decoder.feed(data, size);
    for (int count = 0; count < 64; ++count) {
        net::FrameDecoder::Result r = decoder.next();
        if (r.status == net::FrameDecoder::Status::need_more || r.status == net::FrameDecoder::Status::fatal) break;
        if (r.status == net::FrameDecoder::Status::skipped) continue;
        try {
            net::validate(r.message, net::Sender::server);
        } catch (const net::ProtocolError&) {
            continue;  // answered with Error by the link, never applied
        }
        Snapshot before = snapshot(state);
        insitu::Applied a = insitu::apply_message(state, r.message, offered);
        Snapshot after = snapshot(state);
        if (!a.error.empty()) {
            require(after == before, "a refused message changes nothing");
            require(a.error.find('\n') == std::string::npos, "a refusal is one line");
        }
        if (after.scene != before.scene) require(a.scene_changed, "a changed scene is rendered again");
        if (after.paused != before.paused || after.png_writer != before.png_writer) require(a.state_changed, "a changed state is reported");
        require(!state.scene.sources.empty() && state.scene.sources.size() <= 2, "one or two sources");
        require(state.scene.width <= int(net::kMaxImageSide) && state.scene.height <= int(net::kMaxImageSide),
                "a streamed frame fits ImageSize's limit");
        for (const SourceSpec& s : state.scene.sources)
            require(std::find(offered.begin(), offered.end(), s.name) != offered.end(), "only fields the simulation offers");
    }
    std::string echo = scene_to_json(state.scene);
    require(scene_to_json(parse_scene(echo)) == echo, "the scene echoes the same");
    return 0;
}
