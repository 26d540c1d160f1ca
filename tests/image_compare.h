// Largest absolute channel difference between images, for tests.
#pragma once

#include <cmath>
#include <vector>

#include "render/image.h"

namespace iris::test {

inline float channel_difference(const Vec4& a, const Vec4& b) {
    return std::fmax(std::fmax(std::fabs(a.x - b.x), std::fabs(a.y - b.y)),
                     std::fmax(std::fabs(a.z - b.z), std::fabs(a.w - b.w)));
}

inline float channel_difference(const Vec3& a, const Vec3& b) {
    return std::fmax(std::fabs(a.x - b.x), std::fmax(std::fabs(a.y - b.y), std::fabs(a.z - b.z)));
}

template <typename Pixel>
float max_difference(const std::vector<Pixel>& a, const std::vector<Pixel>& b) {
    if (a.size() != b.size()) return INFINITY;
    float d = 0;
    for (size_t i = 0; i < a.size(); ++i) d = std::fmax(d, channel_difference(a[i], b[i]));
    return d;
}

// RGBA of local images (premultiplied, alpha included); RGB of finished frames.
inline float max_difference(const LocalImage& a, const LocalImage& b) { return max_difference(a.rgba, b.rgba); }
inline float max_difference(const RgbImage& a, const RgbImage& b) { return max_difference(a.pixels, b.pixels); }

}  // namespace iris::test
