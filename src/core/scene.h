// The scene document (docs/SCENE.md): the whole view state, in one value.
// The CLI reads it from a file, steering messages update parts of it, frames echo it back.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/transfer_function.h"
#include "core/vec.h"

namespace iris {

enum class Mode { alpha, mip, iso };
enum class Interpolation { trilinear, nearest };
// How a source is sampled: straight from the field (applying its expression at each of the eight
// cells), from a derived scalar copy of the brick, or from that copy in a hardware 3D texture.
// "auto" takes the texture on a GPU and the derived copy on a CPU when memory allows.
enum class Sampling { automatic, direct, derived, texture };
// How a source's [min, max] (mapped to 0 and 1) is chosen, anew for every step's data:
// "auto": the global minimum and maximum; {"percentile": [lo, hi]}: the values below which lo % and
// hi % of all cells lie (a few hot cells do not wash the rest out; where the two coincide, the
// minimum and maximum); [min, max]: fixed, in the data's own units. The default is the robust one.
enum class RangeMode { automatic, percentile, fixed };
constexpr float kDefaultPercentileLow = 0.01f, kDefaultPercentileHigh = 99.99f;

struct CameraSpec {
    Vec3 position{0, 0, 1};
    Vec3 focus{0, 0, 0};
    Vec3 up{0, 1, 0};
    float fov_y_deg = 45;
    bool orthographic = false;  // "projection": "perspective" | "orthographic"
    float ortho_height = 1;     // world units, orthographic only
};

struct SourceSpec {
    std::string name;             // a field of the data (a --volume NAME, a simulation field)
    std::string expression;       // functor chain applied to the field, e.g. "length | mul(2)"; "" = as is
    RangeMode range_mode = RangeMode::percentile;
    float range_min = 0, range_max = 1;  // fixed
    float percentile_low = kDefaultPercentileLow, percentile_high = kDefaultPercentileHigh;  // in %
    Interpolation interpolation = Interpolation::trilinear;
    TransferFunction transfer_function = default_transfer_function();
    // Optional 2D transfer function: opacity factor over gradient magnitude, as points [g, factor]
    // with g = |grad v| times the reference length (normalised value change per cell). Empty = off.
    std::vector<std::array<float, 2>> gradient_opacity;
};

struct ClipPlane {
    Vec3 point, normal;  // keeps the side the normal points to (world coordinates)
};

struct Clip {
    Vec3 min{0, 0, 0}, max{1, 1, 1};  // fractions of the whole volume, in [0, 1]^3
    std::vector<ClipPlane> planes;    // at most 8
};

struct Scene {
    int width = 512, height = 512;
    CameraSpec camera;
    bool camera_set = false;  // false until a document gives "camera": tools then frame the volume
    Vec3 background{0, 0, 0};
    Mode mode = Mode::alpha;
    float step = 0.5f;       // sample spacing in units of min(dx, dy, dz), (0, 16]
    float weight_a = 1.0f;   // [0, 1]
    float iso_value = 0.5f;  // normalised units, [0, 1]
    std::vector<SourceSpec> sources;  // one or two
    Clip clip;
    Sampling sampling = Sampling::automatic;
    bool empty_space_skipping = true;
};

constexpr int kMaxSources = 2;
constexpr int kMaxClipPlanes = 8;
constexpr int kMaxGradientPoints = 16;  // gradient_opacity points

// Parses a whole scene document over the defaults. Throws iris::Error naming the key on bad input.
Scene parse_scene(const std::string& json_text);

// Applies a partial document to `scene`: every key given replaces the current value, a missing key
// keeps it. All or nothing: on any error `scene` is unchanged and iris::Error names the key.
// A "sources" entry updates the source at its index; an entry with a new "name" replaces it.
void apply_scene_update(Scene& scene, const std::string& json_text);

// The whole scene as a JSON document that parse_scene reads back to an equal scene.
std::string scene_to_json(const Scene& scene);

const char* mode_name(Mode mode);
const char* range_mode_name(RangeMode mode);  // "auto", "percentile", "fixed"

}  // namespace iris
