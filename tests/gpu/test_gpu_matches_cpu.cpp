// The GPU renders what the CPU reference renders: within 1e-4 with software trilinear sampling,
// within 2e-3 through hardware textures (their interpolation weights have 8 fractional bits).
#include <gtest/gtest.h>

#include "io/synthetic.h"
#include "test_support.h"

using namespace iris;
using namespace iris::test;

namespace {

struct Case {
    const char* name;
    Mode mode;
    bool two_sources;
    bool nearest;
    bool clipped;
};

const Grid kGrid{{40, 48, 36}, {1, 0.8f, 1.2f}, {0, 0, 0}};

Scene render_scene(const Case& c, Sampling sampling) {
    Grid grid = kGrid;
    std::string a = std::string(R"({"name": "E", "expression": "length", "interpolation": ")") +
                    (c.nearest ? "nearest" : "trilinear") +
                    R"(", "transfer_function": {"colormap": "red-green", "opacity": {"erf": {"slope": 5, "offset_x": 0.4, "offset_y": 0.3}}}})";
    std::string bsrc = R"({"name": "density", "transfer_function": {"colormap": "temperature", "opacity": {"points": [[0, 0], [0.5, 0.05], [1, 0.4]]}}})";
    Scene scene = scene_with(c.two_sources ? a + "," + bsrc : a, 96, 80);
    scene.mode = c.mode;
    scene.weight_a = 0.55f;
    scene.iso_value = 0.35f;
    scene.sampling = sampling;
    Box box = grid_box(grid);
    Vec3 centre = (box.lo + box.hi) * 0.5f;
    scene.camera.position = centre + Vec3{40, 35, 70};
    scene.camera.focus = centre;
    scene.camera_set = true;
    if (c.clipped) {
        scene.clip.min = {0.1f, 0.2f, 0};
        scene.clip.max = {1, 0.9f, 0.7f};
        scene.clip.planes.push_back({centre, {1, 0.3f, 0.2f}});
    }
    return scene;
}

LocalImage render_on(Backend b, const Case& c, Sampling sampling) {
    Volume volume(b, kGrid);
    volume.add("E", make_example("wake", "E", kGrid.cells), 3);
    volume.add("density", make_example("wake", "density", kGrid.cells));
    Scene scene = render_scene(c, sampling);
    RenderOptions options;
    options.termination = 0;
    return volume.renderer->render(scene, options);
}

float difference(const LocalImage& a, const LocalImage& b, Mode mode) {
    float d = max_difference(a, b);
    if (mode == Mode::mip)
        for (size_t i = 0; i < a.maximum.size(); ++i) d = std::fmax(d, std::fabs(a.maximum[i] - b.maximum[i]));
    return d;
}

const Case kCases[] = {{"alpha one source", Mode::alpha, false, false, false},
                       {"alpha two sources", Mode::alpha, true, false, false},
                       {"alpha nearest clipped", Mode::alpha, true, true, true},
                       {"mip", Mode::mip, true, false, false},
                       {"iso", Mode::iso, true, false, true}};

TEST(GpuMatchesCpu, SoftwareTrilinearWithinOneTenThousandth) {
    if (backend() != Backend::cuda) GTEST_SKIP() << "needs the CUDA backend";
    for (const Case& c : kCases) {
        LocalImage cpu = render_on(Backend::cpu, c, Sampling::derived);
        LocalImage gpu = render_on(Backend::cuda, c, Sampling::derived);
        float d = difference(cpu, gpu, c.mode);
        std::printf("  %-24s derived   max |gpu - cpu| = %.3g\n", c.name, d);
        EXPECT_LT(d, 1e-4f) << c.name;
        LocalImage direct = render_on(Backend::cuda, c, Sampling::direct);
        EXPECT_LT(difference(cpu, direct, c.mode), 1e-4f) << c.name << " (direct)";
    }
}

TEST(GpuMatchesCpu, HardwareTextureWithinTwoThousandths) {
    if (backend() != Backend::cuda) GTEST_SKIP() << "needs the CUDA backend";
    for (const Case& c : kCases) {
        if (c.mode == Mode::iso) continue;  // a texture-filtered surface moves by a fraction of a cell
        LocalImage cpu = render_on(Backend::cpu, c, Sampling::derived);
        LocalImage gpu = render_on(Backend::cuda, c, Sampling::texture);
        // The frames as seen (for mip: the maxima coloured and over the background).
        Scene scene = render_scene(c, Sampling::texture);
        float d = max_difference(finish_image(cpu, scene), finish_image(gpu, scene));
        std::printf("  %-24s texture   max |gpu - cpu| = %.3g\n", c.name, d);
        // Alpha integrates the rounding of the weights away; a maximum shows it (up to 1/512 of the
        // value step between cells), which is why "auto" samples mip and iso in software.
        EXPECT_LT(d, c.mode == Mode::mip ? 5e-3f : 2e-3f) << c.name;
    }
}

}  // namespace
