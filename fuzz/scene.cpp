// The scene document (docs/SCENE.md) from a file or a steering message. Properties: a document that
// parses echoes back (scene_to_json) to one that parses to the same echo; a partial update is all
// or nothing (a rejected update leaves the scene as it was).
#include "core/error.h"
#include "core/scene.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace iris;
    std::string input = fuzz::text(data, size);
    try {
        Scene scene = parse_scene(input);
        std::string echo = scene_to_json(scene);
        fuzz::require(scene_to_json(parse_scene(echo)) == echo, "parse_scene(scene_to_json(s)) echoes the same");
    } catch (const Error&) {
    }
    Scene scene;
    for (const char* name : {"density", "E"}) {
        scene.sources.emplace_back();
        scene.sources.back().name = name;
    }
    std::string before = scene_to_json(scene);
    try {
        apply_scene_update(scene, input);
        std::string echo = scene_to_json(scene);
        fuzz::require(scene_to_json(parse_scene(echo)) == echo, "an updated scene echoes the same");
    } catch (const Error&) {
        fuzz::require(scene_to_json(scene) == before, "a rejected update leaves the scene unchanged");
    }
    return 0;
}
