// Largest absolute channel difference between images, for tests.
#pragma once

#include <cmath>

#include "render/image.h"

namespace iris::test {

inline float max_difference(const LocalImage& a, const LocalImage& b) {
    if (a.rgba.size() != b.rgba.size()) return INFINITY;
    float d = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i) {
        d = std::fmax(d, std::fabs(a.rgba[i].x - b.rgba[i].x));
        d = std::fmax(d, std::fabs(a.rgba[i].y - b.rgba[i].y));
        d = std::fmax(d, std::fabs(a.rgba[i].z - b.rgba[i].z));
        d = std::fmax(d, std::fabs(a.rgba[i].w - b.rgba[i].w));
    }
    return d;
}

inline float max_difference(const RgbImage& a, const RgbImage& b) {
    if (a.pixels.size() != b.pixels.size()) return INFINITY;
    float d = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        d = std::fmax(d, std::fabs(a.pixels[i].x - b.pixels[i].x));
        d = std::fmax(d, std::fabs(a.pixels[i].y - b.pixels[i].y));
        d = std::fmax(d, std::fabs(a.pixels[i].z - b.pixels[i].z));
    }
    return d;
}

}  // namespace iris::test
