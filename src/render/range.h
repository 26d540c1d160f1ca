// How each source's [min, max] is chosen for a frame (docs/RENDERING.md, "The contract";
// docs/SCENE.md "range"): fixed, the global minimum and maximum ("auto"), or percentiles of all
// cells. Percentiles come from histograms of every brick's cells summed over the bricks (over MPI,
// or over the bricks one process renders), refined bin by bin until the bin is a few float steps
// wide, so that the result is the same on every rank and for every decomposition.
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <utility>
#include <vector>

#include "core/scene.h"
#include "exec/device.h"
#include "render/field.h"

namespace iris {

struct RenderOptions;

// What a source's range resolved to for one frame: the values mapped to 0 and 1 and how they were
// found (a percentile range whose two ends coincide falls back to the minimum and maximum: "auto").
struct ResolvedRange {
    float min = 0, max = 0;
    RangeMode mode = RangeMode::automatic;
};

IRIS_CPU_GPU inline uint32_t float_bits(float v) {
#if IRIS_DEVICE_PASS
    return __float_as_uint(v);
#else
    uint32_t u;
    std::memcpy(&u, &v, sizeof u);
    return u;
#endif
}

// A float's place in the order of floats as an unsigned integer (−0 counts as +0; NaN has none).
IRIS_CPU_GPU inline uint32_t ordered_key(float v) {
    uint32_t u = float_bits(v);
    if (u == 0x80000000u) u = 0;  // −0 → +0
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}
inline float from_ordered_key(uint32_t key) {
    const uint32_t u = (key & 0x80000000u) ? (key & 0x7fffffffu) : ~key;
    float v;
    std::memcpy(&v, &u, sizeof v);
    return v;
}

// A key histogram: among the cells whose key's bits above `shift + 8` equal `prefix`, the counts by
// the 8 bits at `shift` (256 entries), then the count of cells whose high bits are below the prefix
// and the count above it: kKeyBins + 2 entries. Shift 24 with prefix 0 counts every cell.
constexpr int kKeyBins = 256;

// The global minimum and maximum of a source, and its global key histogram (every brick's, summed).
struct RangeReduction {
    std::function<std::pair<float, float>(int source)> min_max;
    std::function<std::vector<unsigned long long>(int source, uint32_t prefix, int shift)> histogram;
};

// The values below which `low_percent` and `high_percent` of the cells lie, for a source whose
// global minimum and maximum are `min_max`.
ResolvedRange percentile_range(std::pair<float, float> min_max, float low_percent, float high_percent, int source,
                               const RangeReduction& reduce);

// Every source's range for this frame. Sources that are not fixed also go into
// options.global_range, where the renderers of all bricks take them from.
std::vector<ResolvedRange> resolve_ranges(const Scene& scene, RenderOptions& options, const RangeReduction& reduce);

// The kernel behind a brick's key histogram: the interior cells [brick.lo, brick.hi) of `field`
// through `expression`, counted into `counts` (kKeyBins + 2 entries in backend memory, zeroed here).
// NaN cells are not counted.
void key_histogram_cells(Backend backend, const FieldView& field, const Expression& expression, Brick brick,
                         uint32_t prefix, int shift, unsigned long long* counts);

// The histogram shown under a transfer function: the interior cells whose value lies in [low, high],
// in `bins` equal bins (a value equal to high in the last), into `counts` (bins entries in backend
// memory, zeroed here); cells outside the range and NaN are not counted.
constexpr int kShownHistogramBins = 64;
void value_histogram_cells(Backend backend, const FieldView& field, const Expression& expression, Brick brick, float low,
                           float high, int bins, unsigned long long* counts);

}  // namespace iris
