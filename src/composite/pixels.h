// Pixels as the compositor moves them: flat float records per pixel (alpha: premultiplied RGBA;
// iso: RGBA and depth; mip: the two sources' maxima and depth), their blending, and their wire form
// (runs of active pixels, colour in float32 or float16).
#pragma once

#include <mpi.h>

#include <cstdint>
#include <vector>

#include "composite/compositor.h"
#include "render/image.h"

namespace iris {

struct PixelRecords {
    Mode mode = Mode::alpha;
    int depth_source = 0;
    int width = 0, height = 0;
    int floats_per_pixel = 4;
    int colour_channels = 4;  // the leading channels that float16 may narrow
    std::vector<float> data;

    PixelRecords() = default;
    explicit PixelRecords(const LocalImage& image);
    long long pixels() const { return (long long)width * height; }
    // Records of the same shape holding the empty pixel (transparent, no hit, no maximum).
    PixelRecords empty_like() const;
    // Sets pixels [lo, hi) to the empty pixel.
    void fill_empty(long long lo, long long hi);
    // This over `back` (alpha), the nearer hit (iso), the larger maxima (mip), over pixels [lo, hi).
    void blend_behind(const PixelRecords& back, long long lo, long long hi);
    void copy_from(const PixelRecords& other, long long lo, long long hi);
    bool active(long long pixel) const;
    LocalImage to_image(int width, int height) const;
};

// Appends the pixels [lo, hi) of `records` to `out` in wire form and counts the bytes in `stats`.
void encode_pixels(const PixelRecords& records, long long lo, long long hi, const CompositeOptions& options,
                   std::vector<uint8_t>& out, CompositeStats& stats);
// Writes a message's pixels into `records`, which must hold the empty pixel over [lo, hi).
// Throws iris::Error if the message does not describe exactly that range.
void decode_pixels(const std::vector<uint8_t>& message, PixelRecords& records, long long lo, long long hi);
// Receives one message of unknown size from `source` with `tag`.
void receive_message(MPI_Comm comm, int source, int tag, std::vector<uint8_t>& message);

uint16_t float_to_half(float value);
float half_to_float(uint16_t half);

}  // namespace iris
