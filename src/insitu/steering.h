// Steering: what one message from the server does to the view state. Pure and deterministic, so that
// every rank, given the same messages in the same order, ends in the same state (the plugin
// broadcasts rank 0's messages; each rank applies them itself).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/scene.h"
#include "net/message.h"
#include "net/payloads.h"

namespace iris::insitu {

// Everything a client can steer: the scene (docs/SCENE.md) and the run's own switches.
struct ViewState {
    Scene scene;
    bool paused = false;
    bool png_writer = false;
    net::StreamSettings stream;
    uint32_t image_request = 0;        // a RequestImage waiting to be answered (0: none)
    std::string image_request_format;  // its format
};

// What applying a message did.
struct Applied {
    bool scene_changed = false;   // the picture changes: render again, send SceneState
    bool state_changed = false;   // paused / png writer changed: send SimState
    bool list_sources = false;    // RequestDataSources: answer with AvailableDataSource
    bool image_requested = false; // RequestImage: send a frame now
    std::string error;            // one line for an Error reply; nothing was applied
};

// Applies a message the server sent (already checked by net::validate). `sources` are the
// names the simulation offers; a data source or scene that names another is refused.
Applied apply_message(ViewState& state, const net::Message& message, const std::vector<std::string>& sources);

// The scene a simulation starts with: source `first` (and none B), Red-Green with the default
// opacity, the thesis's oblique bird's-eye view of the grid, `width` x `height`.
Scene initial_scene(const std::string& first, int width, int height, Int3 cells, Vec3 spacing);

}  // namespace iris::insitu
