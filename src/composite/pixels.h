// Pixels as the compositor moves them: flat float records per pixel (alpha: premultiplied RGBA;
// iso: RGBA and depth; mip: the two sources' maxima and depth), their blending, and their wire form
// (runs of active pixels, colour in float32 or float16).
#pragma once

#include <mpi.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "composite/compositor.h"
#include "core/platform.h"
#include "render/image.h"

namespace iris {

// How a mode's pixels are laid out in a record.
struct PixelLayout {
    Mode mode = Mode::alpha;
    int depth_source = 0;
    int floats_per_pixel = 4;
    int colour_channels = 4;  // the leading channels that float16 may narrow
};

PixelLayout pixel_layout(Mode mode, int depth_source);

// One record, on either backend (the host loops below and the GPU-resident compositor's kernels).
// The empty pixel: transparent, no hit, no maximum.
IRIS_CPU_GPU inline void record_empty(const PixelLayout& l, float* d) {
    if (l.mode == Mode::mip) {
        d[0] = d[1] = -1.0f;
        d[2] = INFINITY;
    } else {
        d[0] = d[1] = d[2] = d[3] = 0.0f;
        if (l.mode == Mode::iso) d[4] = INFINITY;
    }
}
// front = front over back (alpha), the nearer hit (iso), the larger maxima (mip).
IRIS_CPU_GPU inline void record_blend_behind(const PixelLayout& l, float* f, const float* b) {
    if (l.mode == Mode::alpha) {
        float t = 1.0f - f[3];
        for (int c = 0; c < 4; ++c) f[c] += b[c] * t;
    } else if (l.mode == Mode::iso) {
        if (b[4] < f[4])
            for (int c = 0; c < 5; ++c) f[c] = b[c];
    } else {
        for (int s = 0; s < 2; ++s)
            if (b[s] > f[s]) {
                f[s] = b[s];
                if (s == l.depth_source) f[2] = b[2];
            }
    }
}
// Whether a record differs from the empty pixel (blending the empty pixel behind changes nothing,
// so inactive pixels need not travel).
IRIS_CPU_GPU inline bool record_active(const PixelLayout& l, const float* d) {
    if (l.mode == Mode::mip) return d[0] >= 0 || d[1] >= 0;
    if (l.mode == Mode::iso) return d[4] < INFINITY;
    return d[3] != 0 || d[0] != 0 || d[1] != 0 || d[2] != 0;
}

// Sets `count` records to the empty pixel.
void fill_empty(const PixelLayout& layout, float* records, long long count);
// front = front over back for `count` records.
void blend_behind(const PixelLayout& layout, float* front, const float* back, long long count);
bool is_active(const PixelLayout& layout, const float* record);

// A whole image as records. In alpha mode the records are the image's own premultiplied RGBA
// (no copy); iso and mip interleave their channels into `data`.
struct PixelRecords {
    PixelLayout layout;
    int width = 0, height = 0;

    explicit PixelRecords(LocalImage&& image);
    PixelRecords(const PixelRecords&) = delete;
    PixelRecords& operator=(const PixelRecords&) = delete;
    long long pixels() const { return (long long)width * height; }
    float* at(long long pixel) { return base_ + size_t(pixel) * layout.floats_per_pixel; }
    const float* at(long long pixel) const { return base_ + size_t(pixel) * layout.floats_per_pixel; }

private:
    LocalImage image_;
    std::vector<float> data_;
    float* base_ = nullptr;
};

// An image of `layout`'s mode from records of all its pixels, x fastest.
LocalImage image_from_records(const PixelLayout& layout, int width, int height, const float* records);

// Appends the pixels [lo, hi), whose records start at `records`, to `out` in wire form and counts
// the bytes in `stats`.
void encode_pixels(const PixelLayout& layout, const float* records, long long lo, long long hi,
                   const CompositeOptions& options, std::vector<uint8_t>& out, CompositeStats& stats);
// records[i - lo] = records[i - lo] over the message's pixel i, for the message's active pixels
// only (an empty pixel behind changes nothing): no dense copy of the part.
void blend_message_behind(const std::vector<uint8_t>& message, const PixelLayout& layout, float* records, long long lo,
                          long long hi);
// Receives one message of unknown size from `source` with `tag`.
void receive_message(MPI_Comm comm, int source, int tag, std::vector<uint8_t>& message);

// The wire form of one message: a header, `runs` (offset from lo, length) pairs, then the
// pixels of the runs in order, each r channels (the colour channels as binary16 when `half`).
struct WireHeader {
    int64_t lo, hi;
    int32_t runs;
    uint8_t half, reserved[3];
};
IRIS_CPU_GPU inline int wire_pixel_bytes(const PixelLayout& l, bool half) {
    return half ? l.colour_channels * 2 + (l.floats_per_pixel - l.colour_channels) * 4 : l.floats_per_pixel * 4;
}
// Checks a message's header and runs against the region [lo, hi) it must describe and returns the
// runs; throws iris::Error otherwise. `header` receives the header.
std::vector<std::pair<int32_t, int32_t>> read_wire_runs(const uint8_t* message, size_t size, const PixelLayout& layout,
                                                         long long lo, long long hi, WireHeader& header);

IRIS_CPU_GPU inline uint32_t float_bits(float value) {
#if IRIS_DEVICE_PASS
    return __float_as_uint(value);
#else
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    return bits;
#endif
}
IRIS_CPU_GPU inline float bits_float(uint32_t bits) {
#if IRIS_DEVICE_PASS
    return __uint_as_float(bits);
#else
    float value;
    std::memcpy(&value, &bits, 4);
    return value;
#endif
}

// IEEE 754 binary16, round to nearest even; values here are colours in [0, 1].
IRIS_CPU_GPU inline uint16_t float_to_half(float value) {
    uint32_t bits = float_bits(value);
    uint32_t sign = (bits >> 16) & 0x8000u;
    int exponent = int((bits >> 23) & 0xff) - 127 + 15;
    uint32_t mantissa = bits & 0x7fffffu;
    if (((bits >> 23) & 0xff) == 0xff) return uint16_t(sign | 0x7c00u | (mantissa ? 0x200u : 0));
    if (exponent >= 31) return uint16_t(sign | 0x7c00u);
    if (exponent <= 0) {
        if (exponent < -10) return uint16_t(sign);
        mantissa |= 0x800000u;
        int shift = 14 - exponent;
        uint32_t half = mantissa >> shift, rest = mantissa & ((1u << shift) - 1), midway = 1u << (shift - 1);
        if (rest > midway || (rest == midway && (half & 1))) ++half;
        return uint16_t(sign | half);
    }
    uint32_t half = sign | (uint32_t(exponent) << 10) | (mantissa >> 13), rest = mantissa & 0x1fffu;
    if (rest > 0x1000u || (rest == 0x1000u && (half & 1))) ++half;
    return uint16_t(half);
}

IRIS_CPU_GPU inline float half_to_float(uint16_t h) {
    uint32_t sign = uint32_t(h & 0x8000u) << 16, exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ffu, bits;
    if (exponent == 0) {
        if (mantissa == 0) {
            bits = sign;
        } else {
            int e = -1;
            do {
                ++e;
                mantissa <<= 1;
            } while (!(mantissa & 0x400u));
            bits = sign | uint32_t(127 - 15 - e) << 23 | (mantissa & 0x3ffu) << 13;
        }
    } else if (exponent == 31) {
        bits = sign | 0x7f800000u | mantissa << 13;
    } else {
        bits = sign | (exponent + 127 - 15) << 23 | mantissa << 13;
    }
    return bits_float(bits);
}

// One pixel in wire form, written to and read from `bytes` (2-byte aligned for half, 4 otherwise).
IRIS_CPU_GPU inline void write_wire_pixel(const PixelLayout& l, bool half, const float* d, uint8_t* bytes) {
    if (!half) {
        for (int c = 0; c < l.floats_per_pixel; ++c) reinterpret_cast<float*>(bytes)[c] = d[c];
        return;
    }
    uint16_t* h = reinterpret_cast<uint16_t*>(bytes);
    for (int c = 0; c < l.colour_channels; ++c) h[c] = float_to_half(d[c]);
    float* rest = reinterpret_cast<float*>(bytes + 2 * l.colour_channels);
    for (int c = l.colour_channels; c < l.floats_per_pixel; ++c) rest[c - l.colour_channels] = d[c];
}
IRIS_CPU_GPU inline void read_wire_pixel(const PixelLayout& l, bool half, const uint8_t* bytes, float* d) {
    if (!half) {
        for (int c = 0; c < l.floats_per_pixel; ++c) d[c] = reinterpret_cast<const float*>(bytes)[c];
        return;
    }
    const uint16_t* h = reinterpret_cast<const uint16_t*>(bytes);
    for (int c = 0; c < l.colour_channels; ++c) d[c] = half_to_float(h[c]);
    const float* rest = reinterpret_cast<const float*>(bytes + 2 * l.colour_channels);
    for (int c = l.colour_channels; c < l.floats_per_pixel; ++c) d[c] = rest[c - l.colour_channels];
}

}  // namespace iris
