#include "render/range.h"

#include <algorithm>
#include <cmath>

#include "exec/atomic.h"
#include "exec/parallel_for.h"
#include "render/renderer.h"

namespace iris {

namespace {

// Where a value is counted: a bin in [0, entries), or -1 for not at all. NaN is never counted.
struct KeyBin {
    uint32_t prefix;
    int shift;
    IRIS_CPU_GPU int operator()(float v) const {
        const uint64_t key = ordered_key(v);
        const uint64_t high = key >> (shift + 8);
        return high < prefix ? kKeyBins : high > prefix ? kKeyBins + 1 : int((key >> shift) & 0xffu);
    }
};

struct ValueBin {
    float low, high, scale;
    int bins;
    IRIS_CPU_GPU int operator()(float v) const {
        if (!(v >= low && v <= high)) return -1;
        const float t = (v - low) * scale;
        return t >= float(bins) ? bins - 1 : (t > 0 ? int(t) : 0);
    }
};

// The interior cells [brick.lo, brick.hi) of `field` through `expression`, counted into `entries`
// counters in backend memory (zeroed here). One thread per row of x cells. Neighbouring cells mostly
// fall into one bin (a smooth field, or the zeros of vacuum), so a row counts runs and adds each run
// once: one atomic per run, not per cell.
template <typename Bin>
void count_cells(Backend backend, const char* what, const FieldView& field, const Expression& expression, Brick brick,
                 int entries, unsigned long long* counts, Bin bin) {
    detail::fill_zero(backend, counts, size_t(entries) * sizeof(unsigned long long));
    const int ny = brick.hi.y - brick.lo.y, nz = brick.hi.z - brick.lo.z;
    if (ny <= 0 || nz <= 0 || brick.hi.x <= brick.lo.x) return;
    parallel_for(backend, what, (long long)ny * nz, [=] IRIS_CPU_GPU(long long row) {
        const int j = brick.lo.y + int(row % ny), k = brick.lo.z + int(row / ny);
        int run_bin = -1;
        unsigned long long run = 0;
        for (int i = brick.lo.x; i < brick.hi.x; ++i) {
            const float v = field_value(field, expression, i, j, k);
            const int b = v == v ? bin(v) : -1;
            if (b < 0) continue;
            if (b != run_bin) {
                if (run) atomic_add(counts + run_bin, run);
                run_bin = b;
                run = 0;
            }
            ++run;
        }
        if (run) atomic_add(counts + run_bin, run);
    });
}

}  // namespace

void key_histogram_cells(Backend backend, const FieldView& field, const Expression& expression, Brick brick,
                         uint32_t prefix, int shift, unsigned long long* counts) {
    count_cells(backend, "key_histogram_cells", field, expression, brick, kKeyBins + 2, counts, KeyBin{prefix, shift});
}

void value_histogram_cells(Backend backend, const FieldView& field, const Expression& expression, Brick brick, float low,
                           float high, int bins, unsigned long long* counts) {
    const float scale = high > low ? float(bins) / (high - low) : 0.0f;
    count_cells(backend, "value_histogram_cells", field, expression, brick, bins, counts, ValueBin{low, high, scale, bins});
}

namespace {

// The k-th smallest cell (1 ≤ k ≤ the cells counted), 8 bits of its key per histogram.
float kth_value(unsigned long long k, const std::vector<unsigned long long>& whole, int source, const RangeReduction& reduce) {
    uint32_t prefix = 0;
    std::vector<unsigned long long> h = whole;
    for (int shift = 24;; shift -= 8) {
        unsigned long long cumulative = h[kKeyBins];  // the cells below the prefix
        int b = 0;
        for (; b < kKeyBins - 1 && cumulative + h[size_t(b)] < k; ++b) cumulative += h[size_t(b)];
        prefix = (prefix << 8) | uint32_t(b);
        if (shift == 0) return from_ordered_key(prefix);
        h = reduce.histogram(source, prefix, shift - 8);
    }
}

}  // namespace

ResolvedRange percentile_range(std::pair<float, float> min_max, float low_percent, float high_percent, int source,
                               const RangeReduction& reduce) {
    ResolvedRange automatic{min_max.first, min_max.second, RangeMode::automatic};
    if (!(min_max.second > min_max.first)) return automatic;  // constant (or no cells)
    std::vector<unsigned long long> whole = reduce.histogram(source, 0, 24);
    unsigned long long total = 0;
    for (int b = 0; b < kKeyBins; ++b) total += whole[size_t(b)];
    if (total == 0) return automatic;
    auto rank = [total](float percent) {
        const double k = std::ceil(double(percent) / 100 * double(total));
        return std::clamp<unsigned long long>((unsigned long long)std::max(k, 1.0), 1, total);
    };
    const float lo = kth_value(rank(low_percent), whole, source, reduce);
    const float hi = kth_value(rank(high_percent), whole, source, reduce);
    if (!(hi > lo)) return automatic;
    return {lo, hi, RangeMode::percentile};
}

std::vector<ResolvedRange> resolve_ranges(const Scene& scene, RenderOptions& options, const RangeReduction& reduce) {
    std::vector<ResolvedRange> out;
    for (size_t s = 0; s < scene.sources.size() && s < size_t(kMaxSources); ++s) {
        const SourceSpec& spec = scene.sources[s];
        if (spec.range_mode == RangeMode::fixed) {
            out.push_back({spec.range_min, spec.range_max, RangeMode::fixed});
            continue;
        }
        std::pair<float, float> min_max = reduce.min_max(int(s));
        ResolvedRange r{min_max.first, min_max.second, RangeMode::automatic};
        if (spec.range_mode == RangeMode::percentile)
            r = percentile_range(min_max, spec.percentile_low, spec.percentile_high, int(s), reduce);
        options.global_range[s] = std::make_pair(r.min, r.max);
        out.push_back(r);
    }
    return out;
}

}  // namespace iris
