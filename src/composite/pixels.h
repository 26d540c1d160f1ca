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

// How a mode's pixels are laid out in a record.
struct PixelLayout {
    Mode mode = Mode::alpha;
    int depth_source = 0;
    int floats_per_pixel = 4;
    int colour_channels = 4;  // the leading channels that float16 may narrow
};

PixelLayout pixel_layout(Mode mode, int depth_source);
// Sets `count` records to the empty pixel (transparent, no hit, no maximum).
void fill_empty(const PixelLayout& layout, float* records, long long count);
// front = front over back (alpha), the nearer hit (iso), the larger maxima (mip), for `count` records.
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
// Writes a message's pixels into `records` (the records of [lo, hi)), which must hold the empty
// pixel. Throws iris::Error if the message does not describe exactly that range.
void decode_pixels(const std::vector<uint8_t>& message, const PixelLayout& layout, float* records, long long lo,
                   long long hi);
// Receives one message of unknown size from `source` with `tag`.
void receive_message(MPI_Comm comm, int source, int tag, std::vector<uint8_t>& message);

uint16_t float_to_half(float value);
float half_to_float(uint16_t half);

}  // namespace iris
