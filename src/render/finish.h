// The last step of a frame, one source for the host and the device: a premultiplied colour over the
// background, quantized to 8 bits per channel. The GPU-resident compositor finishes each rank's
// final region where it lies, so that only 3 bytes per pixel travel to the display rank.
#pragma once

#include <cstdint>

#include "core/platform.h"
#include "core/vec.h"

namespace iris {

// Round to nearest (x + 0.5 truncated: the same as lround for the clamped, non-negative values).
IRIS_CPU_GPU inline uint8_t to_byte(float v) { return uint8_t(int(255.0f * clampf(v, 0.0f, 1.0f) + 0.5f)); }

IRIS_CPU_GPU inline void finish_pixel(Vec4 c, Vec3 background, uint8_t* rgb) {
    float t = 1.0f - c.w;
    rgb[0] = to_byte(c.x + background.x * t);
    rgb[1] = to_byte(c.y + background.y * t);
    rgb[2] = to_byte(c.z + background.z * t);
}

}  // namespace iris
