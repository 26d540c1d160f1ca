// JPEG (libjpeg-turbo) and PNG (libpng) for 8-bit RGB images, rows top to bottom, in memory: the
// simulation encodes its frames with these, the client decodes them.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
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

// How much of a frame the server checks before it forwards it (iris-server --check-frames).
enum class FrameCheck {
    structure,  // the file's structure: cheap, linear in its bytes (below)
    decode,     // the structure, then a whole decode (what a browser will do), at a decode's cost
};

// What is wrong with `bytes` as a `format` ("jpeg" | "png") file of `width` x `height`, as one line;
// "" when nothing is. `structure`:
//  - JPEG: the start marker; marker segments whose lengths stay inside the file; exactly one frame
//    header (baseline, extended or progressive Huffman coding, 8-bit, 1 or 3 components, sampling
//    factors 1..4) of this size; quantisation tables (well-formed, as are Huffman tables) before the
//    first scan; every scan after the frame header, with a well-formed header and entropy-coded data
//    in which 0xFF is followed only by a stuffed 0x00 or a restart marker; the end marker as the
//    last two bytes.
//  - PNG: the signature; chunks whose lengths stay inside the file and whose CRCs match; IHDR first,
//    of this size, 8 bits per sample, grey, RGB, grey+alpha or RGBA, no other compression or filter
//    method; no unknown critical chunk; one run of IDAT chunks holding data that begins with a valid
//    zlib header; IEND last, with nothing after it.
// `decode` also decodes the whole image (libjpeg-turbo: a warning counts as a problem; libpng).
std::string encoded_image_problem(std::span<const uint8_t> bytes, std::string_view format, uint32_t width, uint32_t height,
                                  FrameCheck check = FrameCheck::structure);

}  // namespace iris::net
