// The renderer against closed forms: a homogeneous slab, a linear ramp, a sphere's iso-surface and
// the maximum intensity of known columns.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "render/raycast.h"
#include "test_support.h"

using namespace iris;
using namespace iris::test;

namespace {

const char* kConstantTf =
    R"({"name": "rho", "range": [0, 1], "transfer_function": {"points": [[0, 0.8, 0.4, 0.2], [1, 0.8, 0.4, 0.2]], "opacity": 0.1}})";

TEST(Analytic, HomogeneousSlabTransmittanceAndColour) {
    Grid grid{{16, 12, 20}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("rho", fill(grid.cells, [](int, int, int) { return 0.5; }));
    Scene scene = scene_with(kConstantTf, 16, 12);
    scene.camera = looking_down_z(grid);
    scene.camera_set = true;
    RenderOptions options;
    options.termination = 0;
    // Whole depth, then clipped to a thickness that is no multiple of the step (partial segments).
    for (float clip_max : {1.0f, 0.8137f, 0.33f}) {
        scene.clip.max = {1, 1, clip_max};
        scene.clip.min = {0, 0, 0.071f};
        LocalImage image = volume.renderer->render(scene, options);
        float thickness = (clip_max - 0.071f) * grid.cells.z;  // in reference lengths (spacing 1)
        float kappa = -std::log(1.0f - 0.1f);
        float alpha = 1.0f - std::exp(-kappa * thickness);
        for (const Vec4& p : image.rgba) {
            ASSERT_NEAR(p.w, alpha, 2e-5) << "clip max " << clip_max;
            ASSERT_NEAR(p.x, 0.8f * alpha, 2e-5);
            ASSERT_NEAR(p.y, 0.4f * alpha, 2e-5);
            ASSERT_NEAR(p.z, 0.2f * alpha, 2e-5);
        }
    }
}

TEST(Analytic, ClipPlaneCutsTheTrueLength) {
    Grid grid{{8, 8, 32}, {0.5f, 0.5f, 0.25f}, {-1, 2, 3}};
    Volume volume(backend(), grid);
    volume.add("rho", fill(grid.cells, [](int, int, int) { return 0.5; }));
    Scene scene = scene_with(kConstantTf, 8, 8);
    scene.camera = looking_down_z(grid);
    scene.camera_set = true;
    // Keep z <= z_cut: the normal points to -z.
    float z_cut = 3 + 0.25f * 32 * 0.61803f;
    scene.clip.planes.push_back({{0, 0, z_cut}, {0, 0, -1}});
    RenderOptions options;
    options.termination = 0;
    LocalImage image = volume.renderer->render(scene, options);
    float L = 0.25f;  // reference length: the smallest spacing
    float alpha = 1.0f - std::pow(1.0f - 0.1f, (z_cut - 3) / L);
    for (const Vec4& p : image.rgba) ASSERT_NEAR(p.w, alpha, 2e-5);
}

// A linear ramp along the ray: pre-integration is exact for a value linear between samples, so a
// coarse step matches the integral computed here in double precision. The clip box keeps the ray
// off the half cells at the faces, where the edge clamp bends the ramp.
TEST(Analytic, LinearRampIsPreIntegratedExactly) {
    Grid grid{{4, 4, 40}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("rho", fill(grid.cells, [](int, int, int k) { return (k + 0.5) / 40.0; }));
    const char* tf = R"({"name": "rho", "range": [0, 1], "transfer_function":
        {"points": [[0, 1, 0.2, 0], [1, 0, 0.5, 1]], "opacity": {"points": [[0, 0.01], [1, 0.12]]}}})";
    Scene scene = scene_with(tf, 4, 4);
    scene.camera = looking_down_z(grid);
    scene.camera_set = true;
    scene.clip.min = {0, 0, 1.0f / 40};
    scene.clip.max = {1, 1, 39.0f / 40};
    RenderOptions options;
    options.termination = 0;
    options.table_size = 512;

    // Reference: from z = 39 down to z = 1, v(z) = z / 40.
    const TransferFunction& f = scene.sources[0].transfer_function;
    double T = 1, r = 0, g = 0, b = 0;
    const int n = 400000;
    double h = 38.0 / n;
    for (int i = 0; i < n; ++i) {
        double z = 39 - (i + 0.5) * h;
        Vec4 c = sample_transfer_function(f, float(z / 40));
        double a = 1 - std::exp(std::log(1.0 - c.w) * h);
        r += T * a * c.x;
        g += T * a * c.y;
        b += T * a * c.z;
        T *= 1 - a;
    }
    ASSERT_GT(T, 0.05) << "the back of the ramp must show";
    for (float step : {1.7f, 3.1f}) {
        scene.step = step;
        LocalImage image = volume.renderer->render(scene, options);
        for (const Vec4& p : image.rgba) {
            EXPECT_NEAR(p.w, 1 - T, 2e-5) << "step " << step;
            EXPECT_NEAR(p.x, r, 2e-5) << "step " << step;
            EXPECT_NEAR(p.y, g, 2e-5) << "step " << step;
            EXPECT_NEAR(p.z, b, 2e-5) << "step " << step;
        }
    }
}

TEST(Analytic, SphereIsoSurfaceHitMaskAndDepth) {
    const int n = 48;
    const double cx = 24, cy = 24, cz = 24, radius = 14.3;
    Grid grid{{n, n, n}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    // Distance from the centre, normalised over [0, 40]: the iso value picks the radius.
    volume.add("r", fill(grid.cells, [&](int i, int j, int k) {
                   return std::sqrt((i + 0.5 - cx) * (i + 0.5 - cx) + (j + 0.5 - cy) * (j + 0.5 - cy) +
                                    (k + 0.5 - cz) * (k + 0.5 - cz));
               }));
    Scene scene = scene_with(R"({"name": "r", "range": [0, 40], "transfer_function": {"colormap": "viridis"}})", n, n);
    scene.mode = Mode::iso;
    scene.iso_value = float(radius / 40);
    scene.camera = looking_down_z(grid);
    scene.camera_set = true;
    LocalImage image = volume.renderer->render(scene);
    double camera_z = n + 10;
    int hits = 0;
    for (int py = 0; py < n; ++py)
        for (int px = 0; px < n; ++px) {
            double x = px + 0.5, y = n - py - 0.5;
            double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
            size_t i = size_t(py) * n + px;
            double d = std::sqrt(d2);
            if (d < radius - 0.75) {
                ASSERT_EQ(image.rgba[i].w, 1.0f) << px << "," << py;
                double expected = camera_z - (cz + std::sqrt(radius * radius - d2));
                // Depth within a twentieth of a cell where the surface faces the viewer.
                double tolerance = d < radius - 4 ? 0.05 : 0.25;
                ASSERT_NEAR(image.depth[i], expected, tolerance) << px << "," << py;
                // Lit: never black (head light, two-sided, ambient term).
                ASSERT_GT(image.rgba[i].x + image.rgba[i].y + image.rgba[i].z, 0.05f);
                ++hits;
            } else if (d > radius + 0.75) {
                ASSERT_EQ(image.rgba[i].w, 0.0f) << px << "," << py;
                ASSERT_TRUE(std::isinf(image.depth[i]));
            }
        }
    EXPECT_GT(hits, 400);
}

TEST(Analytic, IsoSurfaceWhereTheGradientVanishesIsNotBlack) {
    // A plateau exactly at the iso value behind a step: the refined hit lies where the gradient is
    // zero on one side; the normal falls back to facing the viewer.
    Grid grid{{8, 8, 16}, {1, 1, 1}, {0, 0, 0}};
    Volume volume(backend(), grid);
    volume.add("v", fill(grid.cells, [](int, int, int k) { return k < 8 ? 1.0 : 0.0; }));
    Scene scene = scene_with(R"({"name": "v", "range": [0, 1], "transfer_function": {"colormap": "grayscale"}})", 8, 8);
    scene.mode = Mode::iso;
    scene.iso_value = 0.5f;
    scene.camera = looking_down_z(grid);
    scene.camera_set = true;
    LocalImage image = volume.renderer->render(scene);
    for (const Vec4& p : image.rgba) {
        ASSERT_EQ(p.w, 1.0f);
        ASSERT_GT(p.x, 0.3f);  // grayscale at 0.5, lit face-on
    }
}

TEST(Analytic, MaximumIntensityOfKnownColumns) {
    Grid grid{{12, 10, 30}, {1, 1, 1}, {0, 0, 0}};
    std::mt19937 random(7);
    std::uniform_real_distribution<float> unit(0, 1);
    std::vector<float> values(12 * 10 * 30);
    for (float& v : values) v = unit(random);
    Volume volume(backend(), grid);
    volume.add("v", values);
    Scene scene = scene_with(R"({"name": "v", "range": [0, 1], "interpolation": "nearest",
        "transfer_function": {"colormap": "inferno", "opacity": {"points": [[0, 0.1], [1, 0.9]]}}})", 12, 10);
    scene.mode = Mode::mip;
    scene.camera = looking_down_z(grid);
    scene.camera_set = true;
    scene.background = {0.2f, 0.3f, 0.4f};
    LocalImage image = volume.renderer->render(scene);
    RgbImage frame = finish_image(image, scene);
    for (int py = 0; py < 10; ++py)
        for (int px = 0; px < 12; ++px) {
            int j = 9 - py;
            float best = 0;
            for (int k = 0; k < 30; ++k) best = std::fmax(best, values[px + 12 * (j + 10 * k)]);
            size_t i = size_t(py) * 12 + px;
            ASSERT_FLOAT_EQ(image.maximum[2 * i], best);
            Vec4 tf = sample_transfer_function(scene.sources[0].transfer_function, best);
            Vec3 expected = Vec3{tf.x, tf.y, tf.z} * tf.w + scene.background * (1 - tf.w);
            ASSERT_NEAR(frame.pixels[i].x, expected.x, 1e-5);
            ASSERT_NEAR(frame.pixels[i].y, expected.y, 1e-5);
            ASSERT_NEAR(frame.pixels[i].z, expected.z, 1e-5);
        }
}

}  // namespace
