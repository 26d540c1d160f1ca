// The scene document (docs/SCENE.md): defaults, partial updates, all-or-nothing errors that name their
// key, and a JSON echo that reads back to the same scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/scene.h"

namespace iris {
namespace {

void expect_equal(Vec3 a, Vec3 b, const std::string& what) {
    EXPECT_EQ(a.x, b.x) << what;
    EXPECT_EQ(a.y, b.y) << what;
    EXPECT_EQ(a.z, b.z) << what;
}

void expect_equal(const TransferFunction& a, const TransferFunction& b, const std::string& what) {
    EXPECT_EQ(a.spec_json, b.spec_json) << what;
    ASSERT_EQ(a.table.size(), b.table.size()) << what;
    for (size_t i = 0; i < a.table.size(); ++i) {
        ASSERT_EQ(a.table[i].x, b.table[i].x) << what << " entry " << i;
        ASSERT_EQ(a.table[i].y, b.table[i].y) << what << " entry " << i;
        ASSERT_EQ(a.table[i].z, b.table[i].z) << what << " entry " << i;
        ASSERT_EQ(a.table[i].w, b.table[i].w) << what << " entry " << i;
    }
}

// Every field of the two scenes.
void expect_equal(const Scene& a, const Scene& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    expect_equal(a.camera.position, b.camera.position, "camera.position");
    expect_equal(a.camera.focus, b.camera.focus, "camera.focus");
    expect_equal(a.camera.up, b.camera.up, "camera.up");
    EXPECT_EQ(a.camera.fov_y_deg, b.camera.fov_y_deg);
    EXPECT_EQ(a.camera.orthographic, b.camera.orthographic);
    EXPECT_EQ(a.camera.ortho_height, b.camera.ortho_height);
    EXPECT_EQ(a.camera_set, b.camera_set);
    expect_equal(a.background, b.background, "background");
    EXPECT_EQ(a.mode, b.mode);
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.weight_a, b.weight_a);
    EXPECT_EQ(a.iso_value, b.iso_value);
    ASSERT_EQ(a.sources.size(), b.sources.size());
    for (size_t i = 0; i < a.sources.size(); ++i) {
        const SourceSpec &s = a.sources[i], &t = b.sources[i];
        EXPECT_EQ(s.name, t.name);
        EXPECT_EQ(s.expression, t.expression);
        EXPECT_EQ(s.range_mode, t.range_mode);
        EXPECT_EQ(s.percentile_low, t.percentile_low);
        EXPECT_EQ(s.percentile_high, t.percentile_high);
        EXPECT_EQ(s.range_min, t.range_min);
        EXPECT_EQ(s.range_max, t.range_max);
        EXPECT_EQ(s.interpolation, t.interpolation);
        expect_equal(s.transfer_function, t.transfer_function, "sources[" + std::to_string(i) + "]");
        EXPECT_EQ(s.gradient_opacity, t.gradient_opacity);
    }
    expect_equal(a.clip.min, b.clip.min, "clip.min");
    expect_equal(a.clip.max, b.clip.max, "clip.max");
    ASSERT_EQ(a.clip.planes.size(), b.clip.planes.size());
    for (size_t i = 0; i < a.clip.planes.size(); ++i) {
        expect_equal(a.clip.planes[i].point, b.clip.planes[i].point, "plane point");
        expect_equal(a.clip.planes[i].normal, b.clip.planes[i].normal, "plane normal");
    }
    EXPECT_EQ(a.sampling, b.sampling);
    EXPECT_EQ(a.empty_space_skipping, b.empty_space_skipping);
}

// The example of docs/SCENE.md ("An example").
const char* kSpecExample = R"({
  "image": {"width": 1024, "height": 768},
  "camera": {"position": [1, 2, 3], "focus": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45},
  "background": [0, 0, 0],
  "mode": "alpha",
  "step": 0.5,
  "weight_a": 1.0,
  "iso_value": 0.5,
  "sources": [
    {"name": "E_magnitude", "range": "auto", "interpolation": "trilinear",
     "transfer_function": {"colormap": "red-green", "opacity": {"erf": {"slope": 5, "offset_x": 0.5, "offset_y": 0.5}}}},
    {"name": "J_magnitude", "range": [0, 1e12], "transfer_function": {"table": [[0,0,0,0],[1,1,1,1]]}}
  ],
  "clip": {"min": [0,0,0], "max": [1,1,1], "planes": []}
})";

// Every field away from its default.
const char* kEverything = R"json({
  "image": {"width": 640, "height": 360},
  "camera": {"position": [0.1, -2.5, 7], "focus": [0.3, 0.2, 0.1], "up": [0, 0, 1], "fov_y_deg": 33.3,
             "projection": "orthographic", "ortho_height": 2.75},
  "background": [0.1, 0.2, 0.3],
  "mode": "iso",
  "step": 0.37,
  "weight_a": 0.7,
  "iso_value": 0.42,
  "sources": [
    {"name": "E", "expression": "length | mul(2)", "range": [-1.5, 3.25], "interpolation": "nearest",
     "transfer_function": {"colormap": "viridis", "reverse": true, "opacity": {"points": [[0, 0], [0.3, 0.1], [1, 0.9]]}},
     "gradient_opacity": [[0, 0.1], [0.5, 1]]},
    {"name": "J", "transfer_function": {"paraview": {"RGBPoints": [-2, 0, 0, 1, 2, 1, 0, 0]}, "opacity": 0.3}}
  ],
  "clip": {"min": [0.1, 0, 0.2], "max": [0.9, 1, 0.6],
           "planes": [{"point": [0.5, 0.5, 0.5], "normal": [1, 0, 0]}, {"point": [0, 0, 0.25], "normal": [0, -1, 1]}]},
  "sampling": "derived",
  "empty_space_skipping": false
})json";

std::string error_of(const std::string& text) {
    try {
        parse_scene(text);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

std::string update_error(Scene& scene, const std::string& text) {
    try {
        apply_scene_update(scene, text);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(Scene, EmptyDocumentGivesTheDefaults) {
    Scene scene = parse_scene("{}");
    expect_equal(scene, Scene{});
    EXPECT_FALSE(scene.camera_set);
    EXPECT_TRUE(scene.sources.empty());
}

TEST(Scene, ReadsTheSpecExample) {
    Scene scene = parse_scene(kSpecExample);
    EXPECT_EQ(scene.width, 1024);
    EXPECT_EQ(scene.height, 768);
    EXPECT_TRUE(scene.camera_set);
    EXPECT_EQ(scene.camera.position.z, 3.0f);
    ASSERT_EQ(scene.sources.size(), 2u);
    EXPECT_EQ(scene.sources[0].name, "E_magnitude");
    EXPECT_EQ(scene.sources[0].range_mode, RangeMode::automatic);
    EXPECT_EQ(scene.sources[1].name, "J_magnitude");
    EXPECT_EQ(scene.sources[1].range_mode, RangeMode::fixed);
    EXPECT_EQ(scene.sources[1].range_max, 1e12f);
    EXPECT_EQ(scene.sources[1].transfer_function.table.back().w, 1.0f);
    EXPECT_EQ(scene.sources[1].interpolation, Interpolation::trilinear);
}

TEST(Scene, ReadsEveryKey) {
    Scene scene = parse_scene(kEverything);
    EXPECT_TRUE(scene.camera.orthographic);
    EXPECT_EQ(scene.camera.ortho_height, 2.75f);
    EXPECT_EQ(scene.mode, Mode::iso);
    EXPECT_EQ(scene.step, 0.37f);
    EXPECT_EQ(scene.sources[0].expression, "length | mul(2)");
    EXPECT_EQ(scene.sources[0].range_min, -1.5f);
    EXPECT_EQ(scene.sources[0].interpolation, Interpolation::nearest);
    ASSERT_EQ(scene.sources[0].gradient_opacity.size(), 2u);
    EXPECT_EQ(scene.sources[0].gradient_opacity[1][0], 0.5f);
    ASSERT_EQ(scene.clip.planes.size(), 2u);
    EXPECT_EQ(scene.clip.planes[1].normal.y, -1.0f);
    EXPECT_EQ(scene.sampling, Sampling::derived);
    EXPECT_FALSE(scene.empty_space_skipping);
}

TEST(Scene, JsonRoundTrips) {
    for (const char* text : {"{}", kSpecExample, kEverything}) {
        Scene scene = parse_scene(text);
        std::string echo = scene_to_json(scene);
        Scene again = parse_scene(echo);
        expect_equal(again, scene);
        EXPECT_EQ(scene_to_json(again), echo);
    }
}

TEST(Scene, JsonRoundTripsAwkwardFloats) {
    // The shortest decimal of this float, read as a double and rounded to float, gives its neighbour.
    Scene scene = parse_scene(R"({"sources": [{"name": "E", "range": [-1e30, 3e38]}]})");
    scene.step = std::strtof("7.038531e-26", nullptr);
    scene.weight_a = std::nextafter(1.0f, 0.0f);
    scene.background = {1e-40f, 0.1f, 0.3f};  // a subnormal too
    expect_equal(parse_scene(scene_to_json(scene)), scene);
}

TEST(Scene, JsonShowsShortNumbers) {
    std::string echo = scene_to_json(parse_scene(R"({"step": 0.1, "background": [0.3, 0, 1]})"));
    EXPECT_NE(echo.find(R"("step":0.1)"), std::string::npos) << echo;
    EXPECT_NE(echo.find(R"("background":[0.3,0.0,1.0])"), std::string::npos) << echo;
}

TEST(Scene, RoundTripsATransferFunctionWithoutADocument) {
    Scene scene = parse_scene(kSpecExample);
    scene.sources[0].transfer_function.spec_json.clear();  // as if built in code
    Scene again = parse_scene(scene_to_json(scene));
    for (size_t i = 0; i < again.sources[0].transfer_function.table.size(); ++i) {
        ASSERT_EQ(again.sources[0].transfer_function.table[i].x, scene.sources[0].transfer_function.table[i].x);
        ASSERT_EQ(again.sources[0].transfer_function.table[i].w, scene.sources[0].transfer_function.table[i].w);
    }
}

TEST(Scene, PartialUpdateKeepsOtherKeys) {
    Scene scene = parse_scene(kEverything);
    Scene before = scene;
    apply_scene_update(scene, R"({"step": 0.25})");
    EXPECT_EQ(scene.step, 0.25f);
    scene.step = before.step;
    expect_equal(scene, before);

    apply_scene_update(scene, R"({"camera": {"fov_y_deg": 60}, "clip": {"max": [1, 1, 1]}})");
    EXPECT_EQ(scene.camera.fov_y_deg, 60.0f);
    expect_equal(scene.camera.position, before.camera.position, "camera.position");
    EXPECT_TRUE(scene.camera.orthographic);
    expect_equal(scene.clip.min, before.clip.min, "clip.min");
    EXPECT_EQ(scene.clip.planes.size(), 2u);
    EXPECT_EQ(scene.clip.max.z, 1.0f);

    apply_scene_update(scene, R"({"clip": {"planes": []}})");
    EXPECT_TRUE(scene.clip.planes.empty());
}

TEST(Scene, CameraSetOnlyWhenGiven) {
    Scene scene = parse_scene(R"({"step": 1})");
    EXPECT_FALSE(scene.camera_set);
    apply_scene_update(scene, R"({"mode": "mip"})");
    EXPECT_FALSE(scene.camera_set);
    apply_scene_update(scene, R"({"camera": {"fov_y_deg": 30}})");
    EXPECT_TRUE(scene.camera_set);
    EXPECT_STREQ(mode_name(scene.mode), "mip");
}

TEST(Scene, SourceUpdatesKeyByKey) {
    Scene scene = parse_scene(kEverything);
    const SourceSpec e = scene.sources[0], j = scene.sources[1];

    // No name, or the same name: the source at that index changes only the keys given.
    apply_scene_update(scene, R"({"sources": [{"range": "auto"}]})");
    ASSERT_EQ(scene.sources.size(), 2u);
    EXPECT_EQ(scene.sources[0].range_mode, RangeMode::automatic);
    EXPECT_EQ(scene.sources[0].expression, e.expression);
    EXPECT_EQ(scene.sources[0].interpolation, Interpolation::nearest);
    EXPECT_EQ(scene.sources[0].gradient_opacity, e.gradient_opacity);
    EXPECT_EQ(scene.sources[0].transfer_function.spec_json, e.transfer_function.spec_json);
    EXPECT_EQ(scene.sources[1].name, "J");  // fewer entries keep the rest

    apply_scene_update(scene, R"({"sources": [{"name": "E", "expression": "x"}, {"interpolation": "nearest"}]})");
    EXPECT_EQ(scene.sources[0].expression, "x");
    EXPECT_EQ(scene.sources[0].gradient_opacity, e.gradient_opacity);
    EXPECT_EQ(scene.sources[1].interpolation, Interpolation::nearest);
    EXPECT_EQ(scene.sources[1].transfer_function.spec_json, j.transfer_function.spec_json);

    // A new name starts from the defaults.
    apply_scene_update(scene, R"({"sources": [{"name": "B"}]})");
    EXPECT_EQ(scene.sources[0].name, "B");
    EXPECT_EQ(scene.sources[0].expression, "");
    EXPECT_EQ(scene.sources[0].range_mode, RangeMode::percentile);  // the default: robust
    EXPECT_EQ(scene.sources[0].percentile_low, kDefaultPercentileLow);
    EXPECT_EQ(scene.sources[0].percentile_high, kDefaultPercentileHigh);
    EXPECT_EQ(scene.sources[0].interpolation, Interpolation::trilinear);
    EXPECT_TRUE(scene.sources[0].gradient_opacity.empty());
    EXPECT_EQ(scene.sources[0].transfer_function.spec_json, default_transfer_function().spec_json);
    EXPECT_EQ(scene.sources[1].name, "J");
}

TEST(Scene, RangeTakesItsThreeForms) {
    Scene scene = parse_scene(R"({"sources": [{"name": "E", "range": {"percentile": [1, 99]}}]})");
    EXPECT_EQ(scene.sources[0].range_mode, RangeMode::percentile);
    EXPECT_EQ(scene.sources[0].percentile_low, 1.0f);
    EXPECT_EQ(scene.sources[0].percentile_high, 99.0f);
    // Each form reads back from the echo.
    for (const char* form : {R"("auto")", R"([-2, 3.5])", R"({"percentile": [0, 100]})", R"({"percentile": [0.5, 99.5]})"}) {
        apply_scene_update(scene, std::string(R"({"sources": [{"range": )") + form + "}]}");
        Scene back = parse_scene(scene_to_json(scene));
        const SourceSpec &a = back.sources[0], &b = scene.sources[0];
        EXPECT_EQ(a.range_mode, b.range_mode) << form;
        if (b.range_mode == RangeMode::percentile) {
            EXPECT_EQ(a.percentile_low, b.percentile_low) << form;
            EXPECT_EQ(a.percentile_high, b.percentile_high) << form;
        }
        if (b.range_mode == RangeMode::fixed) {
            EXPECT_EQ(a.range_min, b.range_min) << form;
        }
    }
    EXPECT_EQ(scene.sources[0].range_min, -2.0f);  // a percentile keeps the last fixed range in memory
}

TEST(Scene, RangeRefusesWhatItCannotMean) {
    Scene scene = parse_scene(R"({"sources": [{"name": "E"}]})");
    const std::pair<const char*, const char*> bad[] = {
        {R"("max")", "sources[0].range: must be \"auto\""},
        {R"({"percentile": [5, 5]})", "0 <= low < high <= 100"},
        {R"({"percentile": [-1, 50]})", "0 <= low < high <= 100"},
        {R"({"percentile": [1, 101]})", "0 <= low < high <= 100"},
        {R"({"percentile": [1]})", "sources[0].range.percentile: must be [low, high]"},
        {R"({"percentile": [1, "x"]})", "sources[0].range.percentile[1]"},
        {R"({"percentiles": [1, 99]})", "unknown key 'sources[0].range.percentiles'"},
        {R"({})", "sources[0].range.percentile: is required"},
        {R"([3, 1])", "min must be less than max"},
    };
    for (const auto& [form, message] : bad) {
        try {
            apply_scene_update(scene, std::string(R"({"sources": [{"range": )") + form + "}]}");
            ADD_FAILURE() << form << " was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << form << ": " << e.what();
        }
        EXPECT_EQ(scene.sources[0].range_mode, RangeMode::percentile) << form;  // nothing applied
    }
}

TEST(Scene, SourceAddedAtTheNextIndex) {
    Scene scene = parse_scene(R"({"sources": [{"name": "E"}]})");
    ASSERT_EQ(scene.sources.size(), 1u);
    apply_scene_update(scene, R"({"sources": [{}, {"name": "J", "range": [0, 5]}]})");
    ASSERT_EQ(scene.sources.size(), 2u);
    EXPECT_EQ(scene.sources[0].name, "E");
    EXPECT_EQ(scene.sources[1].range_max, 5.0f);

    Scene one = parse_scene(R"({"sources": [{"name": "E"}]})");
    std::string message = update_error(one, R"({"sources": [{}, {"range": [0, 5]}]})");
    EXPECT_NE(message.find("sources[1].name: is required for a new source"), std::string::npos) << message;
    EXPECT_EQ(one.sources.size(), 1u);
}

TEST(Scene, FailedUpdateChangesNothing) {
    Scene scene = parse_scene(kEverything);
    const Scene before = scene;
    const char* bad[] = {
        R"({"step": 0.25, "mode": "volume"})",
        R"({"mode": "mip", "sources": [{"expression": "y"}, {"name": "K", "range": [2, 1]}]})",
        R"({"sources": [{"transfer_function": {"colormap": "magma"}}, {"transfer_function": {"colormap": "jet"}}]})",
        R"({"camera": {"position": [0.3, 0.2, 0.1]}})",
        R"({"clip": {"min": [0.95, 0, 0]}, "weight_a": 0.1})",
        R"({"image": {"width": 100, "height": -1}})",
        R"({"step": 0.25} trailing)",
    };
    for (const char* text : bad) {
        EXPECT_NE(update_error(scene, text), "") << text;
        expect_equal(scene, before);
    }
}

TEST(Scene, BadInputNamesItsKey) {
    struct Case {
        std::string text, expected;
    };
    std::string nine_planes = R"({"clip": {"planes": [)";
    for (int i = 0; i < 9; ++i) nine_planes += std::string(i ? "," : "") + R"({"point": [0,0,0], "normal": [1,0,0]})";
    nine_planes += "]}}";
    const Case cases[] = {
        {R"({"step": 0.5)", "scene: invalid JSON: "},
        {R"({"step": 1e999})", "scene: invalid JSON: "},
        {R"([1, 2])", "scene: must be an object"},
        {R"({"fov": 3})", "scene: unknown key 'fov'"},
        {R"({"camera": {"fov": 3}})", "scene: unknown key 'camera.fov'"},
        {R"({"sources": [{"name": "a", "colour": 1}]})", "scene: unknown key 'sources[0].colour'"},
        {R"({"clip": {"planes": [{"point": [0,0,0], "normal": [1,0,0], "d": 1}]}})", "scene: unknown key 'clip.planes[0].d'"},
        {R"({"image": [512, 512]})", "image: must be an object"},
        {R"({"image": {"width": 0}})", "image.width: must be an integer in [1, 16384]"},
        {R"({"image": {"width": 16385}})", "image.width: must be an integer in [1, 16384]"},
        {R"({"image": {"height": 2.5}})", "image.height: must be an integer"},
        {R"({"image": {"height": "512"}})", "image.height: must be an integer"},
        {R"({"camera": {"position": [0, 0]}})", "camera.position: must be an array of 3 numbers"},
        {R"({"camera": {"focus": [0, "1", 0]}})", "camera.focus[1]: must be a finite number"},
        {R"({"camera": {"up": [0, 1e39, 0]}})", "camera.up[1]: must be a finite number"},
        {R"({"camera": {"fov_y_deg": 0}})", "camera.fov_y_deg: must be in (0, 180)"},
        {R"({"camera": {"fov_y_deg": 180}})", "camera.fov_y_deg: must be in (0, 180)"},
        {R"({"camera": {"projection": "fisheye"}})", "camera.projection: must be one of \"perspective\", \"orthographic\""},
        {R"({"camera": {"ortho_height": 0}})", "camera.ortho_height: must be greater than 0"},
        {R"({"camera": {"position": [0, 0, 0]}})", "camera: position and focus must differ"},
        {R"({"camera": {"up": [0, 0, 2]}})", "camera.up: must be non-zero and not parallel"},
        {R"({"camera": {"up": [0, 0, 0]}})", "camera.up: must be non-zero and not parallel"},
        {R"({"background": [0, 0]})", "background: must be an array of 3 numbers in [0, 1]"},
        {R"({"background": [0, 2, 0]})", "background[1]: must be in [0, 1] (got 2)"},
        {R"({"mode": "volume"})", "mode: must be one of \"alpha\", \"mip\", \"iso\" (got \"volume\")"},
        {R"({"mode": 1})", "mode: must be one of"},
        {R"({"step": "0.5"})", "step: must be a finite number"},
        {R"({"step": 0})", "step: must be in (0, 16]"},
        {R"({"step": 16.5})", "step: must be in (0, 16]"},
        {R"({"weight_a": 1.5})", "weight_a: must be in [0, 1]"},
        {R"({"iso_value": -0.1})", "iso_value: must be in [0, 1]"},
        {R"({"sources": []})", "sources: must be an array of 1 to 2 sources"},
        {R"({"sources": {"name": "a"}})", "sources: must be an array of 1 to 2 sources"},
        {R"({"sources": [{"name": "a"}, {"name": "b"}, {"name": "c"}]})", "sources: must be an array of 1 to 2"},
        {R"({"sources": ["a"]})", "sources[0]: must be an object"},
        {R"({"sources": [{"expression": "x"}]})", "sources[0].name: is required for a new source"},
        {R"({"sources": [{"name": ""}]})", "sources[0].name: must not be empty"},
        {R"({"sources": [{"name": 3}]})", "sources[0].name: must be a string"},
        {R"({"sources": [{"name": "a", "expression": 2}]})", "sources[0].expression: must be a string"},
        {R"({"sources": [{"name": "a", "range": [1, 1]}]})", "sources[0].range: min must be less than max"},
        {R"({"sources": [{"name": "a", "range": "fixed"}]})", "sources[0].range: must be \"auto\", [min, max] or {\"percentile\""},
        {R"({"sources": [{"name": "a", "range": [0, null]}]})", "sources[0].range[1]: must be a finite number"},
        {R"({"sources": [{"name": "a", "interpolation": "cubic"}]})", "sources[0].interpolation: must be one of"},
        {R"({"sources": [{"name": "a", "gradient_opacity": [[1, 0.5], [0.5, 1]]}]})",
         "sources[0].gradient_opacity[1][0]: g must increase"},
        {R"({"sources": [{"name": "a", "gradient_opacity": [[-1, 0.5]]}]})",
         "sources[0].gradient_opacity[0][0]: must not be negative"},
        {R"({"sources": [{"name": "a", "gradient_opacity": [[1, 1.5]]}]})",
         "sources[0].gradient_opacity[0][1]: must be in [0, 1]"},
        {R"({"sources": [{"name": "a", "gradient_opacity": [1, 2]}]})",
         "sources[0].gradient_opacity[0]: must be a point [g, factor]"},
        {R"({"sources": [{"name": "a"}, {"name": "b", "transfer_function": {"colormap": "jet"}}]})",
         "sources[1].transfer_function.colormap: must be one of"},
        {R"({"sources": [{"name": "a", "transfer_function": {"colormap": "viridis", "opacity": {"erf": {"slope": "5"}}}}]})",
         "sources[0].transfer_function.opacity.erf.slope: must be a finite number"},
        {R"({"sources": [{"name": "a", "transfer_function": "viridis"}]})", "sources[0].transfer_function: must be an object"},
        {R"({"clip": {"min": [0.5, 0, 0], "max": [0.4, 1, 1]}})", "clip.min[0]: must not exceed clip.max[0]"},
        {R"({"clip": {"min": [0, 0, -0.1]}})", "clip.min[2]: must be in [0, 1]"},
        {R"({"clip": {"max": [0, 0, 1.1]}})", "clip.max[2]: must be in [0, 1]"},
        {R"({"clip": {"planes": [{"point": [0, 0, 0], "normal": [0, 0, 0]}]}})", "clip.planes[0].normal: must not be zero"},
        {R"({"clip": {"planes": [{"point": [0, 0, 0]}]}})", "clip.planes[0].normal: is required"},
        {R"({"clip": {"planes": [[0, 0, 0]]}})", "clip.planes[0]: must be an object"},
        {nine_planes, "clip.planes: must be an array of at most 8 planes"},
        {R"({"sampling": "gpu"})", "sampling: must be one of \"auto\", \"direct\", \"derived\", \"texture\""},
        {R"({"empty_space_skipping": 1})", "empty_space_skipping: must be true or false"},
    };
    for (const Case& c : cases) {
        std::string message = error_of(c.text);
        EXPECT_NE(message.find(c.expected), std::string::npos) << c.text << "\n  gave: " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

TEST(Scene, ExtensionKeys) {
    for (auto [name, sampling] : {std::pair{"auto", Sampling::automatic}, std::pair{"direct", Sampling::direct},
                                  std::pair{"derived", Sampling::derived}, std::pair{"texture", Sampling::texture}}) {
        Scene scene = parse_scene(std::string(R"({"sampling": ")") + name + "\"}");
        EXPECT_EQ(scene.sampling, sampling);
        EXPECT_NE(scene_to_json(scene).find(std::string(R"("sampling":")") + name + "\""), std::string::npos);
    }
    EXPECT_FALSE(parse_scene(R"({"empty_space_skipping": false})").empty_space_skipping);
}

TEST(Scene, ModeNames) {
    EXPECT_STREQ(mode_name(Mode::alpha), "alpha");
    EXPECT_STREQ(mode_name(Mode::mip), "mip");
    EXPECT_STREQ(mode_name(Mode::iso), "iso");
    EXPECT_EQ(parse_scene(R"({"mode": "mip"})").mode, Mode::mip);
    EXPECT_EQ(parse_scene(R"({"mode": "iso"})").mode, Mode::iso);
}

}  // namespace
}  // namespace iris
