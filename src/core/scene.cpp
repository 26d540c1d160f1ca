// The scene document (docs/SCENE.md): parsed over the current state, checked key by key, written back.
#include "core/scene.h"

#include <algorithm>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace iris {
namespace {

using json = nlohmann::json;

constexpr int kMaxImageSide = 16384;

[[noreturn]] void fail(const std::string& path, const std::string& why) { throw Error(path + ": " + why); }

std::string child(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}

std::string element(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

// The shortest decimal that reads back to the same float, so documents show 0.1 rather than
// 0.10000000149011612 and still round-trip exactly.
json number(float v) {
    char text[32];
    auto written = std::to_chars(text, text + sizeof text, v);
    double d = 0;
    std::from_chars(text, written.ptr, d);
    // Read as a double, a decimal can round differently (7.038531e-26 does): keep those exact.
    return float(d) == v ? d : double(v);
}

// For messages: the same shortest decimal, without JSON's trailing ".0".
std::string shown(float v) {
    char text[32];
    return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

// An object whose keys are all known; `path` is "" for the document itself.
const json& object_with(const json& j, std::initializer_list<const char*> allowed, const std::string& path) {
    if (!j.is_object()) fail(path.empty() ? "scene" : path, "must be an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
        bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return it.key() == k; });
        if (!known) throw Error("scene: unknown key '" + child(path, it.key()) + "'");
    }
    return j;
}

// Fields are single precision, so a number beyond it counts as non-finite.
float finite_number(const json& j, const std::string& path) {
    if (!j.is_number()) fail(path, "must be a finite number");
    double v = j.get<double>();
    if (!std::isfinite(v) || std::fabs(v) > FLT_MAX) fail(path, "must be a finite number");
    return float(v);
}

float number_in(const json& j, const std::string& path, float lo, float hi, bool open_lo, bool open_hi) {
    float v = finite_number(j, path);
    if ((open_lo ? v <= lo : v < lo) || (open_hi ? v >= hi : v > hi))
        fail(path, std::string("must be in ") + (open_lo ? "(" : "[") + shown(lo) + ", " + shown(hi) +
                       (open_hi ? ")" : "]") + " (got " + shown(v) + ")");
    return v;
}

float unit_number(const json& j, const std::string& path) { return number_in(j, path, 0, 1, false, false); }

float positive_number(const json& j, const std::string& path) {
    float v = finite_number(j, path);
    if (!(v > 0)) fail(path, "must be greater than 0 (got " + shown(v) + ")");
    return v;
}

float non_negative_number(const json& j, const std::string& path) {
    float v = finite_number(j, path);
    if (!(v >= 0)) fail(path, "must not be negative (got " + shown(v) + ")");
    return v;
}

int image_side(const json& j, const std::string& path) {
    std::string why = "must be an integer in [1, " + std::to_string(kMaxImageSide) + "]";
    if (!j.is_number()) fail(path, why);
    double v = j.get<double>();
    if (!(v >= 1 && v <= kMaxImageSide) || v != std::floor(v)) fail(path, why);
    return int(v);
}

bool boolean(const json& j, const std::string& path) {
    if (!j.is_boolean()) fail(path, "must be true or false");
    return j.get<bool>();
}

std::string text(const json& j, const std::string& path) {
    if (!j.is_string()) fail(path, "must be a string");
    return j.get<std::string>();
}

// One of `names` (given in enum order), as its index.
template <size_t N>
int choice(const json& j, const std::string& path, const char* const (&names)[N]) {
    std::string list;
    for (const char* name : names) list += (list.empty() ? "\"" : ", \"") + std::string(name) + "\"";
    if (!j.is_string()) fail(path, "must be one of " + list);
    for (size_t i = 0; i < N; ++i)
        if (j.get<std::string>() == names[i]) return int(i);
    fail(path, "must be one of " + list + " (got \"" + j.get<std::string>() + "\")");
}

constexpr const char* kModeNames[] = {"alpha", "mip", "iso"};
constexpr const char* kProjectionNames[] = {"perspective", "orthographic"};
constexpr const char* kInterpolationNames[] = {"trilinear", "nearest"};
constexpr const char* kSamplingNames[] = {"auto", "direct", "derived", "texture"};

Vec3 vec3(const json& j, const std::string& path) {
    if (!j.is_array() || j.size() != 3) fail(path, "must be an array of 3 numbers");
    return {finite_number(j[0], element(path, 0)), finite_number(j[1], element(path, 1)),
            finite_number(j[2], element(path, 2))};
}

Vec3 unit_vec3(const json& j, const std::string& path) {
    if (!j.is_array() || j.size() != 3) fail(path, "must be an array of 3 numbers in [0, 1]");
    return {unit_number(j[0], element(path, 0)), unit_number(j[1], element(path, 1)),
            unit_number(j[2], element(path, 2))};
}

void apply_image(Scene& scene, const json& j) {
    object_with(j, {"width", "height"}, "image");
    if (j.contains("width")) scene.width = image_side(j["width"], "image.width");
    if (j.contains("height")) scene.height = image_side(j["height"], "image.height");
}

void apply_camera(CameraSpec& camera, const json& j) {
    object_with(j, {"position", "focus", "up", "fov_y_deg", "projection", "ortho_height"}, "camera");
    if (j.contains("position")) camera.position = vec3(j["position"], "camera.position");
    if (j.contains("focus")) camera.focus = vec3(j["focus"], "camera.focus");
    if (j.contains("up")) camera.up = vec3(j["up"], "camera.up");
    if (j.contains("fov_y_deg")) camera.fov_y_deg = number_in(j["fov_y_deg"], "camera.fov_y_deg", 0, 180, true, true);
    if (j.contains("projection"))
        camera.orthographic = choice(j["projection"], "camera.projection", kProjectionNames) == 1;
    if (j.contains("ortho_height"))
        camera.ortho_height = positive_number(j["ortho_height"], "camera.ortho_height");
}

// A camera that defines a view: checked on the merged state, since an update may move one point.
// In double precision, so that points far apart cannot overflow.
void check_camera(const CameraSpec& camera) {
    double view[3], up[3];
    for (int a = 0; a < 3; ++a) {
        view[a] = double(camera.focus[a]) - camera.position[a];
        up[a] = camera.up[a];
    }
    double cross[3] = {up[1] * view[2] - up[2] * view[1], up[2] * view[0] - up[0] * view[2],
                       up[0] * view[1] - up[1] * view[0]};
    auto norm = [](const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
    if (norm(view) == 0) fail("camera", "position and focus must differ");
    if (!(norm(cross) > 1e-6 * norm(up) * norm(view)))
        fail("camera.up", "must be non-zero and not parallel to focus - position");
}

std::vector<std::array<float, 2>> gradient_points(const json& j, const std::string& path) {
    if (!j.is_array() || j.size() > size_t(kMaxGradientPoints))
        fail(path, "must be an array of at most " + std::to_string(kMaxGradientPoints) + " points [g, factor]");
    std::vector<std::array<float, 2>> points;
    for (size_t i = 0; i < j.size(); ++i) {
        std::string at = element(path, i);
        if (!j[i].is_array() || j[i].size() != 2) fail(at, "must be a point [g, factor]");
        float g = non_negative_number(j[i][0], element(at, 0));
        if (!points.empty() && g <= points.back()[0])
            fail(element(at, 0), "g must increase (previous point has " + shown(points.back()[0]) + ")");
        points.push_back({g, unit_number(j[i][1], element(at, 1))});
    }
    return points;
}

void apply_source_keys(SourceSpec& source, const json& j, const std::string& path) {
    if (j.contains("expression")) source.expression = text(j["expression"], child(path, "expression"));
    if (j.contains("range")) {
        const json& range = j["range"];
        std::string at = child(path, "range");
        const char* forms = "must be \"auto\", [min, max] or {\"percentile\": [low, high]}";
        if (range.is_string()) {
            if (range.get<std::string>() != "auto") fail(at, forms);
            source.range_mode = RangeMode::automatic;
        } else if (range.is_object()) {
            object_with(range, {"percentile"}, at);
            std::string pat = child(at, "percentile");
            if (!range.contains("percentile")) fail(pat, "is required in an object range");
            const json& p = range["percentile"];
            if (!p.is_array() || p.size() != 2) fail(pat, "must be [low, high] in % (e.g. [0.01, 99.99])");
            float lo = finite_number(p[0], element(pat, 0)), hi = finite_number(p[1], element(pat, 1));
            if (!(lo >= 0 && hi <= 100 && lo < hi))
                fail(pat, "must satisfy 0 <= low < high <= 100 (got [" + shown(lo) + ", " + shown(hi) + "])");
            source.range_mode = RangeMode::percentile;
            source.percentile_low = lo;
            source.percentile_high = hi;
        } else {
            if (!range.is_array() || range.size() != 2) fail(at, forms);
            float lo = finite_number(range[0], element(at, 0)), hi = finite_number(range[1], element(at, 1));
            if (!(lo < hi)) fail(at, "min must be less than max (got [" + shown(lo) + ", " + shown(hi) + "])");
            source.range_mode = RangeMode::fixed;
            source.range_min = lo;
            source.range_max = hi;
        }
    }
    if (j.contains("interpolation"))
        source.interpolation =
            Interpolation(choice(j["interpolation"], child(path, "interpolation"), kInterpolationNames));
    if (j.contains("transfer_function")) {
        std::string at = child(path, "transfer_function");
        source.transfer_function = parse_transfer_function(j["transfer_function"].dump(), at);
    }
    if (j.contains("gradient_opacity"))
        source.gradient_opacity = gradient_points(j["gradient_opacity"], child(path, "gradient_opacity"));
}

// Entry i updates sources[i] key by key unless it names a different field; then, or past the end,
// it starts a new source from the defaults. Entries past those given are kept.
void apply_sources(Scene& scene, const json& j) {
    if (!j.is_array() || j.empty() || j.size() > size_t(kMaxSources))
        fail("sources", "must be an array of 1 to " + std::to_string(kMaxSources) + " sources");
    for (size_t i = 0; i < j.size(); ++i) {
        std::string path = element("sources", i);
        const json& entry = object_with(
            j[i], {"name", "expression", "range", "interpolation", "transfer_function", "gradient_opacity"}, path);
        bool named = entry.contains("name");
        std::string name = named ? text(entry["name"], child(path, "name")) : "";
        if (named && name.empty()) fail(child(path, "name"), "must not be empty");
        bool existing = i < scene.sources.size() && (!named || name == scene.sources[i].name);
        if (!existing && !named) fail(child(path, "name"), "is required for a new source");
        SourceSpec source = existing ? scene.sources[i] : SourceSpec{};
        if (named) source.name = name;
        apply_source_keys(source, entry, path);
        if (i < scene.sources.size())
            scene.sources[i] = std::move(source);
        else
            scene.sources.push_back(std::move(source));
    }
}

void apply_clip(Clip& clip, const json& j) {
    object_with(j, {"min", "max", "planes"}, "clip");
    if (j.contains("min")) clip.min = unit_vec3(j["min"], "clip.min");
    if (j.contains("max")) clip.max = unit_vec3(j["max"], "clip.max");
    if (j.contains("planes")) {
        const json& planes = j["planes"];
        if (!planes.is_array() || planes.size() > size_t(kMaxClipPlanes))
            fail("clip.planes", "must be an array of at most " + std::to_string(kMaxClipPlanes) + " planes");
        clip.planes.clear();
        for (size_t i = 0; i < planes.size(); ++i) {
            std::string path = element("clip.planes", i);
            object_with(planes[i], {"point", "normal"}, path);
            for (const char* key : {"point", "normal"})
                if (!planes[i].contains(key)) fail(child(path, key), "is required");
            ClipPlane plane{vec3(planes[i]["point"], child(path, "point")),
                            vec3(planes[i]["normal"], child(path, "normal"))};
            if (length(plane.normal) == 0) fail(child(path, "normal"), "must not be zero");
            clip.planes.push_back(plane);
        }
    }
}

void check_clip(const Clip& clip) {
    for (int a = 0; a < 3; ++a)
        if (clip.min[a] > clip.max[a])
            fail(element("clip.min", a), "must not exceed clip.max[" + std::to_string(a) + "] (" +
                                             shown(clip.min[a]) + " > " + shown(clip.max[a]) + ")");
}

void apply_document(Scene& scene, const json& doc) {
    object_with(doc,
                {"image", "camera", "background", "mode", "step", "weight_a", "iso_value", "sources", "clip",
                 "sampling", "empty_space_skipping"},
                "");
    if (doc.contains("image")) apply_image(scene, doc["image"]);
    if (doc.contains("camera")) {
        apply_camera(scene.camera, doc["camera"]);
        scene.camera_set = true;
    }
    if (doc.contains("background")) scene.background = unit_vec3(doc["background"], "background");
    if (doc.contains("mode")) scene.mode = Mode(choice(doc["mode"], "mode", kModeNames));
    if (doc.contains("step")) scene.step = number_in(doc["step"], "step", 0, 16, true, false);
    if (doc.contains("weight_a")) scene.weight_a = unit_number(doc["weight_a"], "weight_a");
    if (doc.contains("iso_value")) scene.iso_value = unit_number(doc["iso_value"], "iso_value");
    if (doc.contains("sources")) apply_sources(scene, doc["sources"]);
    if (doc.contains("clip")) apply_clip(scene.clip, doc["clip"]);
    if (doc.contains("sampling")) scene.sampling = Sampling(choice(doc["sampling"], "sampling", kSamplingNames));
    if (doc.contains("empty_space_skipping"))
        scene.empty_space_skipping = boolean(doc["empty_space_skipping"], "empty_space_skipping");
    check_camera(scene.camera);
    check_clip(scene.clip);
}

json parse_document(const std::string& text) {
    try {
        return json::parse(text);
    } catch (const json::exception& e) {
        std::string reason = e.what();
        size_t bracket = reason.find("] ");
        if (reason.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) reason = reason.substr(bracket + 2);
        std::replace(reason.begin(), reason.end(), '\n', ' ');
        throw Error("scene: invalid JSON: " + reason);
    }
}

json array(Vec3 v) { return json::array({number(v.x), number(v.y), number(v.z)}); }

json range_json(const SourceSpec& s) {
    switch (s.range_mode) {
    case RangeMode::automatic: return "auto";
    case RangeMode::percentile: return {{"percentile", {number(s.percentile_low), number(s.percentile_high)}}};
    case RangeMode::fixed: break;
    }
    return json::array({number(s.range_min), number(s.range_max)});
}

json transfer_function_json(const TransferFunction& tf) {
    if (!tf.spec_json.empty()) return json::parse(tf.spec_json);
    // Built in code without a document: the baked table itself reads back exactly.
    json table = json::array();
    for (const Vec4& e : tf.table) table.push_back({number(e.x), number(e.y), number(e.z), number(e.w)});
    return {{"table", table}};
}

}  // namespace

Scene parse_scene(const std::string& json_text) {
    Scene scene;
    apply_scene_update(scene, json_text);
    return scene;
}

void apply_scene_update(Scene& scene, const std::string& json_text) {
    json doc = parse_document(json_text);
    Scene next = scene;  // all or nothing: only a fully checked state is assigned
    apply_document(next, doc);
    scene = std::move(next);
}

std::string scene_to_json(const Scene& scene) {
    json doc;
    doc["image"] = {{"width", scene.width}, {"height", scene.height}};
    // Without a camera the tools frame the volume; writing one would fix that framing.
    if (scene.camera_set) {
        const CameraSpec& c = scene.camera;
        doc["camera"] = {{"position", array(c.position)},
                         {"focus", array(c.focus)},
                         {"up", array(c.up)},
                         {"fov_y_deg", number(c.fov_y_deg)},
                         {"projection", kProjectionNames[c.orthographic ? 1 : 0]},
                         {"ortho_height", number(c.ortho_height)}};
    }
    doc["background"] = array(scene.background);
    doc["mode"] = mode_name(scene.mode);
    doc["step"] = number(scene.step);
    doc["weight_a"] = number(scene.weight_a);
    doc["iso_value"] = number(scene.iso_value);
    // A scene without sources (the tools add them from their data) has no "sources" key: an empty
    // array would not read back.
    if (!scene.sources.empty()) {
        json sources = json::array();
        for (const SourceSpec& s : scene.sources) {
            json gradient = json::array();
            for (const auto& p : s.gradient_opacity) gradient.push_back({number(p[0]), number(p[1])});
            sources.push_back({{"name", s.name},
                               {"expression", s.expression},
                               {"range", range_json(s)},
                               {"interpolation", kInterpolationNames[int(s.interpolation)]},
                               {"transfer_function", transfer_function_json(s.transfer_function)},
                               {"gradient_opacity", gradient}});
        }
        doc["sources"] = sources;
    }
    json planes = json::array();
    for (const ClipPlane& p : scene.clip.planes) planes.push_back({{"point", array(p.point)}, {"normal", array(p.normal)}});
    doc["clip"] = {{"min", array(scene.clip.min)}, {"max", array(scene.clip.max)}, {"planes", planes}};
    doc["sampling"] = kSamplingNames[int(scene.sampling)];
    doc["empty_space_skipping"] = scene.empty_space_skipping;
    return doc.dump();
}

const char* mode_name(Mode mode) { return kModeNames[int(mode)]; }

const char* range_mode_name(RangeMode mode) {
    switch (mode) {
    case RangeMode::automatic: return "auto";
    case RangeMode::percentile: return "percentile";
    case RangeMode::fixed: return "fixed";
    }
    return "auto";
}

}  // namespace iris
