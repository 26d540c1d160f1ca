// A source's range (render/range.h): percentiles of all cells, found by a radix select over key
// histograms, equal to the sorted values themselves; the fall-backs; and the same answer from bricks
// summed as from the whole (so every rank and decomposition maps the same values to the same colours).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "render/range.h"
#include "image_compare.h"
#include "test_support.h"

using namespace iris;
using namespace iris::test;

namespace {

const Grid kGrid{{40, 30, 20}, {1, 1, 1}, {0, 0, 0}};

// The nearest-rank percentile: the k-th smallest value, k = ⌈q/100 · N⌉.
float exact_percentile(std::vector<float> v, float percent) {
    std::sort(v.begin(), v.end());
    const double k = std::ceil(double(percent) / 100 * double(v.size()));
    return v[size_t(std::clamp(k, 1.0, double(v.size()))) - 1];
}

RangeReduction own(Renderer& r, const Scene& scene) {
    RangeReduction reduce;
    reduce.min_max = [&](int s) { return r.local_range(scene, s); };
    reduce.histogram = [&](int s, uint32_t prefix, int shift) { return r.local_key_histogram(scene, s, prefix, shift); };
    return reduce;
}

// Smooth random values (a log-normal spread over four decades) and a few hot cells far above them.
std::vector<float> field_with_hot_cells(int hot) {
    std::mt19937 random(7);
    std::normal_distribution<float> normal(0, 2);
    std::vector<float> v = fill(kGrid.cells, [&](int, int, int) { return std::exp(normal(random)); });
    for (int n = 0; n < hot; ++n) v[size_t(n) * 977] = 1e9f;
    return v;
}

}  // namespace

TEST(Ranges, OrderedKeysKeepTheOrderOfFloats) {
    const float values[] = {-1e30f, -2.5f, -1e-30f, -0.0f, 0.0f, 1e-40f, 1e-30f, 1.0f, 2.5f, 3e38f};
    for (size_t i = 0; i + 1 < std::size(values); ++i) {
        EXPECT_LE(ordered_key(values[i]), ordered_key(values[i + 1])) << values[i] << " " << values[i + 1];
        EXPECT_EQ(from_ordered_key(ordered_key(values[i])), values[i] + 0.0f);
    }
    EXPECT_EQ(ordered_key(-0.0f), ordered_key(0.0f));
}

TEST(Ranges, KeyHistogramCountsEveryInteriorCellOnce) {
    std::vector<float> v = field_with_hot_cells(3);
    v[5] = NAN;
    Volume volume(backend(), kGrid);
    volume.add("f", v);
    Scene scene = scene_with(R"({"name": "f"})", 8, 8);
    std::vector<unsigned long long> h = volume.renderer->local_key_histogram(scene, 0, 0, 24);
    ASSERT_EQ(h.size(), size_t(kKeyBins) + 2);
    std::vector<unsigned long long> want(size_t(kKeyBins) + 2, 0);
    for (float x : v)
        if (x == x) ++want[ordered_key(x) >> 24];
    EXPECT_EQ(h, want);  // and the NaN uncounted
    // One level down, among the cells of the fullest top byte: the rest are below or above it.
    const uint32_t top = uint32_t(std::max_element(want.begin(), want.end()) - want.begin());
    std::vector<unsigned long long> next = volume.renderer->local_key_histogram(scene, 0, top, 16);
    std::vector<unsigned long long> expect(size_t(kKeyBins) + 2, 0);
    for (float x : v) {
        if (!(x == x)) continue;
        const uint32_t k = ordered_key(x);
        ++expect[(k >> 24) < top ? kKeyBins : (k >> 24) > top ? kKeyBins + 1 : (k >> 16) & 0xff];
    }
    EXPECT_EQ(next, expect);
    EXPECT_THROW(volume.renderer->local_key_histogram(scene, 0, 1, 24), Error);
    EXPECT_THROW(volume.renderer->local_key_histogram(scene, 0, 0, 12), Error);
}

TEST(Ranges, ValueHistogramCountsTheCellsWithinTheRange) {
    std::vector<float> v = field_with_hot_cells(3);
    v[7] = NAN;
    Volume volume(backend(), kGrid);
    volume.add("f", v);
    Scene scene = scene_with(R"({"name": "f"})", 8, 8);
    std::vector<unsigned long long> h = volume.renderer->local_value_histogram(scene, 0, 0.5f, 4.5f, 8);
    std::vector<unsigned long long> want(8, 0);
    for (float x : v)
        if (x >= 0.5f && x <= 4.5f) ++want[size_t(std::min(7, int((x - 0.5f) * (8 / 4.0f))))];
    EXPECT_EQ(h, want);  // the hot cells, the rest outside [0.5, 4.5] and the NaN uncounted
    EXPECT_THROW(volume.renderer->local_value_histogram(scene, 0, 2, 1, 8), Error);
    EXPECT_THROW(volume.renderer->local_value_histogram(scene, 0, 0, 1, 0), Error);
}

TEST(Ranges, PercentilesMatchTheSortedValuesAndIgnoreHotCells) {
    std::vector<float> v = field_with_hot_cells(2);
    Volume volume(backend(), kGrid);
    volume.add("f", v);
    for (auto [lo, hi] : {std::pair{0.01f, 99.99f}, std::pair{1.0f, 99.0f}, std::pair{25.0f, 75.0f}}) {
        Scene scene = scene_with(R"({"name": "f"})", 8, 8);
        scene.sources[0].percentile_low = lo;
        scene.sources[0].percentile_high = hi;
        RenderOptions options;
        std::vector<ResolvedRange> r = resolve_ranges(scene, options, own(*volume.renderer, scene));
        ASSERT_EQ(r.size(), 1u);
        EXPECT_EQ(r[0].mode, RangeMode::percentile);
        EXPECT_EQ(r[0].min, exact_percentile(v, lo));
        EXPECT_EQ(r[0].max, exact_percentile(v, hi));
        ASSERT_TRUE(options.global_range[0]);
        EXPECT_EQ(options.global_range[0]->first, r[0].min);
        EXPECT_LT(r[0].max, 1e6f);  // the two hot cells (1e9) are 8e-5 of the cells
    }
    Scene automatic = scene_with(R"({"name": "f", "range": "auto"})", 8, 8);
    RenderOptions options;
    EXPECT_EQ(resolve_ranges(automatic, options, own(*volume.renderer, automatic))[0].max, 1e9f);
    Scene fixed = scene_with(R"({"name": "f", "range": [2, 3]})", 8, 8);
    RenderOptions untouched;
    ResolvedRange f = resolve_ranges(fixed, untouched, own(*volume.renderer, fixed))[0];
    EXPECT_EQ(f.mode, RangeMode::fixed);
    EXPECT_EQ(f.min, 2.0f);
    EXPECT_FALSE(untouched.global_range[0]);
}

TEST(Ranges, CoincidingPercentilesFallBackToTheMinimumAndMaximum) {
    // Vacuum before the laser: zero but for a few cells. Both percentiles are 0; the range must still
    // show the few cells (the minimum and maximum), not be empty.
    std::vector<float> v(size_t(kGrid.cells.x) * kGrid.cells.y * kGrid.cells.z, 0.0f);
    v[100] = 3;
    v[101] = 5;
    Volume volume(backend(), kGrid);
    volume.add("f", v);
    Scene scene = scene_with(R"({"name": "f"})", 8, 8);
    RenderOptions options;
    ResolvedRange r = resolve_ranges(scene, options, own(*volume.renderer, scene))[0];
    EXPECT_EQ(r.mode, RangeMode::automatic);
    EXPECT_EQ(r.min, 0.0f);
    EXPECT_EQ(r.max, 5.0f);
    // A constant field stays constant (min = max: the client says so).
    std::fill(v.begin(), v.end(), 2.5f);
    Volume flat(backend(), kGrid);
    flat.add("f", v);
    ResolvedRange c = resolve_ranges(scene, options, own(*flat.renderer, scene))[0];
    EXPECT_EQ(c.min, 2.5f);
    EXPECT_EQ(c.max, 2.5f);
}

TEST(Ranges, BricksSummedGiveTheWholeVolumesPercentiles) {
    std::vector<float> v = field_with_hot_cells(4);
    Scene scene = scene_with(R"js({"name": "f", "expression": "mul(-2)", "range": {"percentile": [0.5, 99.5]}})js", 8, 8);
    Volume whole(backend(), kGrid);
    whole.add("f", v);
    RenderOptions one;
    ResolvedRange w = resolve_ranges(scene, one, own(*whole.renderer, scene))[0];
    // Two bricks along x, each its own renderer over the same memory.
    std::vector<std::unique_ptr<Renderer>> bricks;
    for (Brick b : {Brick{{0, 0, 0}, {17, 30, 20}}, Brick{{17, 0, 0}, {40, 30, 20}}}) {
        bricks.push_back(std::make_unique<Renderer>(backend()));
        bricks.back()->set_domain(kGrid, b);
        bricks.back()->set_field("f", scalar_view(whole.memory.back().data(), {0, 0, 0}, kGrid.cells));
    }
    RangeReduction summed;
    summed.min_max = [&](int s) {
        auto a = bricks[0]->local_range(scene, s), b = bricks[1]->local_range(scene, s);
        return std::pair{std::min(a.first, b.first), std::max(a.second, b.second)};
    };
    summed.histogram = [&](int s, uint32_t prefix, int shift) {
        auto a = bricks[0]->local_key_histogram(scene, s, prefix, shift), b = bricks[1]->local_key_histogram(scene, s, prefix, shift);
        for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
        return a;
    };
    RenderOptions two;
    ResolvedRange t = resolve_ranges(scene, two, summed)[0];
    EXPECT_EQ(t.min, w.min);
    EXPECT_EQ(t.max, w.max);
    std::vector<float> doubled(v.size());
    for (size_t n = 0; n < v.size(); ++n) doubled[n] = -2 * v[n];
    EXPECT_EQ(w.min, exact_percentile(doubled, 0.5f));
    EXPECT_EQ(w.max, exact_percentile(doubled, 99.5f));
}

TEST(Ranges, ARendererAloneUsesItsOwnPercentiles) {
    // Without a global range (one brick rendered on its own) a hot cell must not wash the picture
    // out: the percentile range renders like the same range given as fixed.
    std::mt19937 random(3);
    std::uniform_real_distribution<float> uniform(0, 1);
    std::vector<float> v = fill(kGrid.cells, [&](int, int, int) { return uniform(random); });
    v[1234] = v[4321] = 1e9f;
    Volume volume(backend(), kGrid);
    volume.add("f", v);
    Scene robust = scene_with(R"({"name": "f", "transfer_function": {"colormap": "viridis", "opacity": 0.2}})", 24, 20);
    robust.camera = default_camera(kGrid, robust.width, robust.height);
    robust.camera_set = true;
    RenderOptions options;
    ResolvedRange r = resolve_ranges(robust, options, own(*volume.renderer, robust))[0];
    Scene fixed = robust;
    fixed.sources[0].range_mode = RangeMode::fixed;
    fixed.sources[0].range_min = r.min;
    fixed.sources[0].range_max = r.max;
    EXPECT_EQ(max_difference(volume.renderer->render(robust), volume.renderer->render(fixed)), 0.0f);
    Scene automatic = robust;
    automatic.sources[0].range_mode = RangeMode::automatic;
    // With "auto" the two hot cells map every other cell to the bottom of the scale.
    EXPECT_GT(max_difference(volume.renderer->render(robust), volume.renderer->render(automatic)), 0.2f);
}
