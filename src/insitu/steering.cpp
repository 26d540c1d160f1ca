#include "insitu/steering.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "render/field.h"
#include "render/renderer.h"

namespace iris::insitu {

using nlohmann::json;

namespace {

json vec3(Vec3 v) { return json::array({v.x, v.y, v.z}); }

bool offered(const std::vector<std::string>& sources, const std::string& name) {
    return std::find(sources.begin(), sources.end(), name) != sources.end();
}

// A scene update, all or nothing, refused when it names a source the simulation does not offer.
Applied update_scene(ViewState& state, const std::string& update, const std::vector<std::string>& sources) {
    Applied result;
    Scene next = state.scene;
    try {
        apply_scene_update(next, update);
    } catch (const std::exception& e) {
        result.error = std::string("SceneUpdate: ") + e.what();
        return result;
    }
    for (const SourceSpec& s : next.sources)
        if (!offered(sources, s.name)) {
            result.error = "SceneUpdate: sources: the simulation offers no field '" + s.name + "'";
            return result;
        }
    if (next.sources.empty()) {
        result.error = "SceneUpdate: sources: a scene needs one or two sources";
        return result;
    }
    // The scene allows larger images for iris-render; a frame on the link is at most ImageSize's limit.
    if (next.width > int(net::kMaxImageSide) || next.height > int(net::kMaxImageSide)) {
        result.error = "SceneUpdate: image: a streamed frame is at most " + std::to_string(net::kMaxImageSide) + " pixels a side";
        return result;
    }
    result.scene_changed = scene_to_json(next) != scene_to_json(state.scene);
    state.scene = std::move(next);
    return result;
}

}  // namespace

Applied apply_message(ViewState& state, const net::Message& m, const std::vector<std::string>& sources) {
    using net::MessageId;
    Applied result;
    auto source_update = [&](int index, const json& fields) {
        json list = json::array();
        for (int i = 0; i < index; ++i) list.push_back(json::object());
        list.push_back(fields);
        return json{{"sources", list}}.dump();
    };
    try {
        switch (m.id) {
            case MessageId::CameraPosition:
                return update_scene(state, json{{"camera", {{"position", vec3(net::decode_vec3(m))}}}}.dump(), sources);
            case MessageId::CameraFocalPoint:
                return update_scene(state, json{{"camera", {{"focus", vec3(net::decode_vec3(m))}}}}.dump(), sources);
            case MessageId::Weighting:
                return update_scene(state, json{{"weight_a", net::decode_scalar(m)}}.dump(), sources);
            case MessageId::IsoSurfaceValue:
                return update_scene(state, json{{"iso_value", net::decode_scalar(m)}}.dump(), sources);
            case MessageId::BackgroundColor:
                return update_scene(state, json{{"background", vec3(net::decode_vec3(m))}}.dump(), sources);
            case MessageId::Clipping: {
                net::Box b = net::decode_box(m);
                return update_scene(state, json{{"clip", {{"min", {b[0], b[1], b[2]}}, {"max", {b[3], b[4], b[5]}}}}}.dump(), sources);
            }
            case MessageId::TransferFunctionA:
            case MessageId::TransferFunctionB: {
                int index = m.id == MessageId::TransferFunctionA ? 0 : 1;
                if (index >= int(state.scene.sources.size())) {
                    result.error = "TransferFunctionB: there is no source B (send DataSourceB first)";
                    return result;
                }
                json table = json::array();
                for (const net::Rgba& e : net::decode_table(m)) table.push_back({e[0], e[1], e[2], e[3]});
                return update_scene(state, source_update(index, {{"transfer_function", {{"table", table}}}}), sources);
            }
            case MessageId::DataSourceA:
            case MessageId::DataSourceB: {
                int index = m.id == MessageId::DataSourceA ? 0 : 1;
                std::string name = net::decode_text(m);
                if (index == 1 && name.empty()) {  // no source B
                    if (state.scene.sources.size() > 1) {
                        state.scene.sources.resize(1);
                        result.scene_changed = true;
                    }
                    return result;
                }
                if (!offered(sources, name)) {
                    result.error = net::message_name(m.id) + ": the simulation offers no field '" + name + "'";
                    return result;
                }
                // A new field keeps the transfer function of the slot (the thesis's behaviour); its
                // range is found again from the data, in the default way (percentiles).
                json fields{{"name", name},
                            {"range", {{"percentile", {kDefaultPercentileLow, kDefaultPercentileHigh}}}},
                            {"expression", ""}};
                if (index < int(state.scene.sources.size()))
                    fields["transfer_function"] = json::parse(scene_to_json(state.scene))["sources"][index]["transfer_function"];
                if (index == 1 && state.scene.sources.empty()) {
                    result.error = "DataSourceB: there is no source A";
                    return result;
                }
                return update_scene(state, source_update(index, fields), sources);
            }
            case MessageId::CompositingModeAlphaBlend:
                return update_scene(state, R"({"mode": "alpha"})", sources);
            case MessageId::CompositingModeIsoSurface:
                return update_scene(state, R"({"mode": "iso"})", sources);
            case MessageId::CompositingModeMIP:
                return update_scene(state, R"({"mode": "mip"})", sources);
            case MessageId::ImageSize: {
                net::ImageSize size = net::decode_image_size(m);
                return update_scene(state, json{{"image", {{"width", size.width}, {"height", size.height}}}}.dump(), sources);
            }
            case MessageId::SceneUpdate:
                return update_scene(state, std::string(m.payload.begin(), m.payload.end()), sources);
            case MessageId::SimPause:
            case MessageId::SimPlay: {
                bool paused = m.id == MessageId::SimPause;
                result.state_changed = paused != state.paused;
                state.paused = paused;
                return result;
            }
            case MessageId::PngWriterOn:
            case MessageId::PngWriterOff: {
                bool on = m.id == MessageId::PngWriterOn;
                result.state_changed = on != state.png_writer;
                state.png_writer = on;
                return result;
            }
            case MessageId::RequestDataSources:
                result.list_sources = true;
                return result;
            case MessageId::StreamSettings: {
                net::StreamSettings s = net::decode_stream_settings(m);
                result.scene_changed = s.format != state.stream.format || s.quality != state.stream.quality ||
                                       s.scale != state.stream.scale;
                state.stream = s;
                return result;
            }
            case MessageId::RequestImage: {
                net::ImageRequest r = net::decode_image_request(m);
                state.image_request = r.request == 0 ? 1 : r.request;
                state.image_request_format = r.format;
                result.image_requested = true;
                return result;
            }
            case MessageId::CloseConnection:
            case MessageId::Error:
            case MessageId::NoMessage:
                return result;
            default:
                result.error = net::message_name(m.id) + ": not a message the simulation takes";
                return result;
        }
    } catch (const std::exception& e) {
        result = Applied{};
        result.error = e.what();
        return result;
    }
}

Scene initial_scene(const std::string& first, int width, int height, Int3 cells, Vec3 spacing) {
    Scene scene;
    scene.width = width;
    scene.height = height;
    SourceSpec source;
    source.name = first;
    source.transfer_function = default_transfer_function();
    scene.sources.push_back(source);
    Grid grid{cells, spacing, {0, 0, 0}};
    scene.camera = default_camera(grid, width, height);
    scene.camera_set = true;
    return scene;
}

}  // namespace iris::insitu
