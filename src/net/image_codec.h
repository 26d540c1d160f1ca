// JPEG (libjpeg-turbo) and PNG (libpng) for 8-bit RGB images, rows top to bottom, in memory: the
// simulation encodes its frames with these, the client decodes them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace iris::net {

// `rgb` holds w*h*3 bytes. quality 1..100. Throws iris::Error on bad arguments or a codec failure.
std::vector<uint8_t> encode_jpeg(const uint8_t* rgb, int w, int h, int quality);
// Lossless; `compression` 0 (fastest) .. 9 (smallest).
std::vector<uint8_t> encode_png(const uint8_t* rgb, int w, int h, int compression = 1);

struct RgbImage {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;  // width*height*3
};

// A JPEG or PNG file (told apart by its first bytes) as RGB8, at most 8192 pixels a side (the
// largest frame). Throws iris::Error when the bytes are neither, are damaged or claim more.
RgbImage decode_rgb(std::span<const uint8_t> encoded);

}  // namespace iris::net
