// Convergence, bricks, partial segments and the equivalence of the renderer's options.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "composite/serial.h"
#include "io/synthetic.h"
#include "test_support.h"

using namespace iris;
using namespace iris::test;

namespace {

const char* kSmoothTf = R"({"name": "density", "transfer_function": {"colormap": "red-green",
    "opacity": {"erf": {"slope": 4, "offset_x": 0.5, "offset_y": 0.2}}}})";
const char* kSecondTf = R"({"name": "shell", "range": [0, 1.5], "transfer_function": {"colormap": "temperature",
    "opacity": {"points": [[0, 0], [0.4, 0.05], [1, 0.3]]}}})";

// Two blob volumes, "density" and "shell", cut to whatever region a brick asks for.
BrickLoader blob_fields(Grid grid, unsigned seed_a, unsigned seed_b) {
    return [=](Int3 lo, Int3 extent) {
        std::vector<BrickField> fields{{"density", 1, {}}, {"shell", 1, {}}};
        for (int f = 0; f < 2; ++f) {
            fields[f].values.resize(size_t(extent.x) * extent.y * extent.z);
            fill_example(Backend::cpu, "blobs", "density", grid.cells, lo, extent, fields[f].values.data(),
                         f == 0 ? seed_a : seed_b);
        }
        return fields;
    };
}

CameraSpec oblique(Grid g, Vec3 direction, float distance_scale = 1.6f) {
    Box box = grid_box(g);
    Vec3 centre = (box.lo + box.hi) * 0.5f;
    CameraSpec c;
    c.position = centre + normalize(direction) * (length(box.hi - box.lo) * distance_scale);
    c.focus = centre;
    c.up = {0, 1, 0};
    c.fov_y_deg = 40;
    return c;
}

TEST(Convergence, CoarseStepMatchesFineStepWithinTwoThousandths) {
    // Blobs at least three cells wide: smooth at the scale of a step. (Between samples the trilinear
    // field is not linear; that error falls with the square of the step.)
    Grid grid{{40, 40, 40}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("density", make_example("blobs", "density", grid.cells, 3));
    volume.add("shell", make_example("blobs", "density", grid.cells, 11));
    for (int sources = 1; sources <= 2; ++sources) {
        Scene scene = scene_with(sources == 1 ? std::string(kSmoothTf) : std::string(kSmoothTf) + "," + kSecondTf, 40, 40);
        scene.weight_a = 0.6f;
        // Software trilinear on every backend: this tests the integration, not the texture's weights.
        scene.sampling = Sampling::derived;
        scene.camera = oblique(grid, {0.5f, 0.7f, 1});
        scene.camera_set = true;
        RenderOptions options;
        options.termination = 0;
        scene.step = 0.5f;
        RgbImage coarse = finish_image(volume.renderer->render(scene, options), scene);
        scene.step = 0.01f;
        RgbImage fine = finish_image(volume.renderer->render(scene, options), scene);
        float brightest = 0;
        for (const Vec3& p : fine.pixels) brightest = std::fmax(brightest, p.x + p.y + p.z);
        ASSERT_GT(brightest, 0.3f) << "the scene must show something";
        float difference = max_difference(coarse, fine);
        std::printf("  %d source(s): max difference step 0.5 against step 0.01 = %.3g\n", sources, difference);
        EXPECT_LT(difference, 2e-3f) << sources << " source(s)";
    }
}

// Rendering k bricks alone and blending them in visibility order equals the whole render.
TEST(Bricks, SplitRendersEqualTheWhole) {
    Grid grid{{20, 18, 22}, {1, 0.9f, 1.1f}, {-3, 1, 2}};
    BrickLoader load = blob_fields(grid, 5, 8);
    std::vector<CameraSpec> cameras{oblique(grid, {0.3f, 0.8f, 1}), oblique(grid, {-1, -0.2f, 0.4f}),
                                    oblique(grid, {0, 0, -1}),      // along an axis
                                    oblique(grid, {0.2f, -1, 0.3f}, 0.2f)};  // inside the volume
    cameras[2].up = {0, 1, 0};
    CameraSpec ortho = oblique(grid, {0.6f, 0.5f, -0.7f});
    ortho.orthographic = true;
    ortho.ortho_height = 30;
    cameras.push_back(ortho);
    std::vector<Int3> splits{{2, 1, 1}, {1, 2, 2}, {2, 2, 2}, {3, 1, 2}};
    RenderOptions options;
    options.termination = 0;
    for (Mode mode : {Mode::alpha, Mode::mip, Mode::iso}) {
        Scene scene = scene_with(std::string(kSmoothTf) + "," + kSecondTf, 32, 28);
        scene.mode = mode;
        scene.weight_a = 0.7f;
        scene.iso_value = 0.45f;
        scene.sampling = Sampling::derived;  // exactness holds for software trilinear; textures round weights
        scene.clip.min = {0.05f, 0, 0.1f};
        scene.clip.planes.push_back({{0, 10, 12}, {0.2f, -1, 0.1f}});
        for (const CameraSpec& camera : cameras) {
            scene.camera = camera;
            scene.camera_set = true;
            LocalImage whole = render_serial(backend(), grid, Decomposition{{1, 1, 1}}, load, scene, options);
            RgbImage whole_frame = finish_image(whole, scene);
            for (Int3 split : splits) {
                LocalImage parts = render_serial(backend(), grid, Decomposition{split}, load, scene, options);
                EXPECT_LT(max_difference(finish_image(parts, scene), whole_frame), 1e-5f)
                    << mode_name(mode) << " split " << split.x << "x" << split.y << "x" << split.z << " camera at "
                    << camera.position.x << "," << camera.position.y << "," << camera.position.z;
            }
        }
    }
}

// Scenes that reach further past a brick (iso normals, gradient opacity, large steps, previews)
// load more guard layers and still split exactly; mip depths follow the weighted source.
TEST(Bricks, GuardsFollowTheScene) {
    Grid grid{{20, 16, 18}, {1, 1, 1}, {0, 0, 0}};
    BrickLoader load = blob_fields(grid, 31, 32);
    RenderOptions options;
    options.termination = 0;
    struct Variant {
        const char* name;
        Mode mode;
        float step, iso, weight;
        bool gradient;
        int preview;
    };
    const Variant variants[] = {{"iso near faces", Mode::iso, 0.5f, 0.3f, 0.7f, false, 1},
                                {"gradient opacity", Mode::alpha, 0.5f, 0.5f, 0.7f, true, 1},
                                {"step 2", Mode::alpha, 2.0f, 0.5f, 0.7f, false, 1},
                                {"preview 4", Mode::alpha, 0.5f, 0.5f, 0.7f, false, 4},
                                {"mip, weight_a 0", Mode::mip, 0.5f, 0.5f, 0.0f, false, 1}};
    for (const Variant& v : variants) {
        Scene scene = scene_with(std::string(kSmoothTf) + "," + kSecondTf, 36, 30);
        scene.mode = v.mode;
        scene.step = v.step;
        scene.iso_value = v.iso;
        scene.weight_a = v.weight;
        scene.sampling = Sampling::derived;
        if (v.gradient) scene.sources[0].gradient_opacity = {{0, 0.2f}, {0.1f, 1}};
        scene.camera = oblique(grid, {0.5f, 0.4f, 1});
        scene.camera_set = true;
        options.preview_factor = v.preview;
        LocalImage whole = render_serial(backend(), grid, Decomposition{{1, 1, 1}}, load, scene, options);
        LocalImage parts = render_serial(backend(), grid, Decomposition{{2, 2, 2}}, load, scene, options);
        EXPECT_LT(max_difference(finish_image(parts, scene), finish_image(whole, scene)), 1e-5f) << v.name;
        for (size_t i = 0; i < whole.depth.size(); ++i)
            if (std::isfinite(whole.depth[i])) {
                ASSERT_NEAR(parts.depth[i], whole.depth[i], 1e-3f) << v.name;
            }
    }
}

TEST(Bricks, TooFewGuardLayersAreNamed) {
    Grid grid{{16, 16, 16}, {1, 1, 1}, {0, 0, 0}};
    Renderer renderer(backend());
    renderer.set_domain(grid, Brick{{0, 0, 0}, {8, 16, 16}});
    Int3 lo{0, 0, 0}, extent{9, 16, 16};  // one guard layer beyond x = 8
    std::vector<float> values = make_example("blobs", "density", extent, 2);
    Buffer<float> memory(backend(), values.size());
    memory.upload(values.data(), values.size());
    renderer.set_field("density", scalar_view(memory.data(), lo, extent));
    Scene scene = scene_with(kSmoothTf, 16, 16);
    scene.camera = oblique(grid, {0.5f, 0.4f, 1});
    scene.camera_set = true;
    EXPECT_NO_THROW(renderer.render(scene));  // alpha at step 0.5 needs one layer
    scene.mode = Mode::iso;
    try {
        renderer.render(scene);
        FAIL() << "iso needs two guard layers";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("needs 2 guard layers"), std::string::npos) << e.what();
    }
}

// Moving the volume by fractions of a step changes the image smoothly: the entry and exit segments
// are integrated over their true length, so no sample pops in or out.
TEST(PartialSegments, ShiftingTheVolumeBySubStepAmountsHasNoJump) {
    Grid grid{{16, 16, 16}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("rho", fill(grid.cells, [](int i, int j, int k) { return 0.3 + 0.02 * (i + j + k); }));
    Scene scene = scene_with(R"({"name": "rho", "range": [0, 1.5],
        "transfer_function": {"colormap": "grayscale", "opacity": 0.3}})", 16, 16);
    scene.camera = looking_down_z(grid);
    scene.camera.orthographic = false;
    scene.camera.fov_y_deg = 30;
    scene.camera_set = true;
    scene.step = 2.0f;  // large steps make any popping obvious
    RenderOptions options;
    options.termination = 0;
    std::vector<float> centre_alpha;
    for (int s = 0; s <= 40; ++s) {
        volume.renderer->set_domain(Grid{grid.cells, grid.spacing, {0, 0, -0.05f * s}}, Brick{{0, 0, 0}, grid.cells});
        volume.add("rho", fill(grid.cells, [](int i, int j, int k) { return 0.3 + 0.02 * (i + j + k); }));
        LocalImage image = volume.renderer->render(scene, options);
        centre_alpha.push_back(image.rgba[8 * 16 + 8].x);
    }
    // One whole step of 2 cells at A = 0.3 per cell changes a pixel by ~0.2; moving 0.05 cells must
    // change it by a small fraction of that, every time.
    for (size_t s = 1; s < centre_alpha.size(); ++s) EXPECT_LT(std::fabs(centre_alpha[s] - centre_alpha[s - 1]), 4e-3f) << s;
}

TEST(Options, EmptySpaceSkippingChangesNothing) {
    Grid grid{{40, 36, 32}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("density", make_example("blobs", "density", grid.cells, 21));
    // Opacity zero below 0.35: most blocks are empty.
    Scene scene = scene_with(R"({"name": "density", "transfer_function": {"colormap": "plasma",
        "opacity": {"points": [[0, 0], [0.35, 0], [0.6, 0.2], [1, 0.6]]}}})", 48, 40);
    scene.camera = oblique(grid, {0.4f, 0.6f, 1});
    scene.camera_set = true;
    scene.iso_value = 0.6f;
    RenderOptions options;
    options.termination = 0;
    for (Mode mode : {Mode::alpha, Mode::iso, Mode::mip}) {
        scene.mode = mode;
        scene.empty_space_skipping = true;
        RgbImage skipped = finish_image(volume.renderer->render(scene, options), scene);
        scene.empty_space_skipping = false;
        RgbImage full = finish_image(volume.renderer->render(scene, options), scene);
        EXPECT_LT(max_difference(skipped, full), 1e-6f) << mode_name(mode);
    }
}

TEST(Options, VectorFieldsExpressionsAndSamplingAgree) {
    Grid grid{{14, 12, 10}, {1, 1, 1}, {0, 0, 0}};
    std::vector<float> vectors = make_example("wake", "E", grid.cells);
    std::vector<float> magnitude(vectors.size() / 3);
    for (size_t i = 0; i < magnitude.size(); ++i)
        magnitude[i] = 2 * std::sqrt(vectors[3 * i] * vectors[3 * i] + vectors[3 * i + 1] * vectors[3 * i + 1] +
                                     vectors[3 * i + 2] * vectors[3 * i + 2]);
    // The same data as three separate component arrays (structure of arrays).
    std::vector<float> planar(vectors.size());
    for (size_t i = 0; i < magnitude.size(); ++i)
        for (int c = 0; c < 3; ++c) planar[c * magnitude.size() + i] = vectors[3 * i + c];
    Volume volume(backend(), grid);
    volume.add("E", vectors, 3);
    volume.add("E2", magnitude);
    volume.memory.emplace_back(backend(), planar.size());
    volume.memory.back().upload(planar.data(), planar.size());
    FieldView soa = scalar_view(volume.memory.back().data(), {0, 0, 0}, grid.cells);
    soa.components = 3;
    soa.component_stride = (long long)magnitude.size();
    volume.renderer->set_field("Esoa", soa);

    const char* tf = R"(, "range": [0, 3], "transfer_function": {"colormap": "viridis", "opacity": 0.15}})";
    Scene reference = scene_with(std::string(R"({"name": "E2")") + tf, 24, 24);
    reference.camera = oblique(grid, {1, 0.5f, 0.8f});
    reference.camera_set = true;
    reference.sampling = Sampling::derived;
    RenderOptions options;
    options.termination = 0;
    LocalImage expected = volume.renderer->render(reference, options);
    for (const char* name : {"E", "Esoa"})
        for (Sampling sampling : {Sampling::direct, Sampling::derived}) {
            Scene scene = scene_with(std::string(R"({"name": ")") + name + R"x(", "expression": "length | mul(2)")x" + tf, 24, 24);
            scene.camera = reference.camera;
            scene.camera_set = true;
            scene.sampling = sampling;
            EXPECT_LT(max_difference(volume.renderer->render(scene, options), expected), 2e-6f) << name;
        }
}

TEST(Options, GradientOpacityScalesTheMedium) {
    Grid grid{{16, 16, 16}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("density", make_example("blobs", "density", grid.cells, 4));
    Scene scene = scene_with(kSmoothTf, 24, 24);
    scene.camera = oblique(grid, {0.2f, 0.3f, 1});
    scene.camera_set = true;
    RenderOptions options;
    options.termination = 0;
    LocalImage plain = volume.renderer->render(scene, options);
    scene.sources[0].gradient_opacity = {{0, 1}, {10, 1}};
    EXPECT_LT(max_difference(volume.renderer->render(scene, options), plain), 1e-5f);
    scene.sources[0].gradient_opacity = {{0, 0}, {10, 0}};
    LocalImage none = volume.renderer->render(scene, options);
    for (const Vec4& p : none.rgba) ASSERT_EQ(p.w, 0.0f);
    // Opacity only where the value changes fast: less than the plain render, more than nothing.
    scene.sources[0].gradient_opacity = {{0, 0}, {0.05f, 1}};
    LocalImage edges = volume.renderer->render(scene, options);
    double sum_plain = 0, sum_edges = 0;
    for (size_t i = 0; i < plain.rgba.size(); ++i) {
        sum_plain += plain.rgba[i].w;
        sum_edges += edges.rgba[i].w;
    }
    EXPECT_GT(sum_edges, 0.05 * sum_plain);
    EXPECT_LT(sum_edges, sum_plain);
}

TEST(Options, PreviewRendersFewerRaysAtALargerStep) {
    Grid grid{{24, 24, 24}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("density", make_example("blobs", "density", grid.cells, 9));
    Scene scene = scene_with(kSmoothTf, 64, 48);
    scene.camera = oblique(grid, {0.2f, 0.6f, 1});
    scene.camera_set = true;
    RenderOptions options;
    LocalImage full = volume.renderer->render(scene, options);
    options.preview_factor = 4;
    LocalImage preview = volume.renderer->render(scene, options);
    EXPECT_EQ(preview.width, 16);
    EXPECT_EQ(preview.height, 12);
    RgbImage a = finish_image(full, scene), b = finish_image(preview, scene);
    ASSERT_EQ(b.width, 64);
    double mean_a = 0, mean_b = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        mean_a += a.pixels[i].x + a.pixels[i].y + a.pixels[i].z;
        mean_b += b.pixels[i].x + b.pixels[i].y + b.pixels[i].z;
    }
    EXPECT_NEAR(mean_b / mean_a, 1.0, 0.05);
}

TEST(Options, BadInputIsNamed) {
    Grid grid{{8, 8, 8}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("density", make_example("blobs", "density", grid.cells, 1));
    Scene scene = scene_with(R"({"name": "nothing"})", 8, 8);
    scene.camera_set = true;
    scene.camera.position = {4, 4, 30};
    scene.camera.focus = {4, 4, 4};
    try {
        volume.renderer->render(scene);
        FAIL() << "a missing field must be named";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("sources[0].name: no field 'nothing'"), std::string::npos) << e.what();
    }
    scene = scene_with(R"({"name": "density", "expression": "length"})", 8, 8);
    scene.camera_set = true;
    scene.camera.position = {4, 4, 30};
    EXPECT_THROW(volume.renderer->render(scene), Error);
    scene = scene_with(R"x({"name": "density", "expression": "mul(x)"})x", 8, 8);
    scene.camera_set = true;
    EXPECT_THROW(volume.renderer->render(scene), Error);
}

}  // namespace
