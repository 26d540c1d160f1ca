#include "net/image_codec.h"

#include <png.h>
#include <turbojpeg.h>
#include <zlib.h>

#include <cstring>
#include <string>

#include "core/error.h"
#include "net/message.h"

namespace iris::net {

namespace {

void check_arguments(const uint8_t* rgb, int w, int h, const char* what) {
    if (!rgb || w < 1 || h < 1 || w > 65535 || h > 65535)
        throw Error(std::string(what) + ": bad image (" + std::to_string(w) + "x" + std::to_string(h) + ")");
}

struct TurboHandle {
    tjhandle handle;
    explicit TurboHandle(tjhandle h) : handle(h) {
        if (!handle) throw Error("libjpeg-turbo: cannot start a codec");
    }
    ~TurboHandle() { tjDestroy(handle); }
};

void append_png_bytes(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + length);
}

}  // namespace

std::vector<uint8_t> encode_jpeg(const uint8_t* rgb, int w, int h, int quality) {
    check_arguments(rgb, w, h, "encode_jpeg");
    if (quality < 1 || quality > 100) throw Error("encode_jpeg: quality " + std::to_string(quality) + " is outside 1…100");
    TurboHandle codec(tjInitCompress());
    unsigned char* jpeg = nullptr;
    unsigned long size = 0;
    // 4:2:0 above quality 90 visibly smears thin field lines; below it the bytes matter more.
    int subsampling = quality >= 90 ? TJSAMP_444 : TJSAMP_420;
    if (tjCompress2(codec.handle, rgb, w, 0, h, TJPF_RGB, &jpeg, &size, subsampling, quality, TJFLAG_FASTDCT) != 0) {
        std::string why = tjGetErrorStr2(codec.handle);
        tjFree(jpeg);
        throw Error("encode_jpeg: " + why);
    }
    std::vector<uint8_t> out(jpeg, jpeg + size);
    tjFree(jpeg);
    return out;
}

std::vector<uint8_t> encode_png(const uint8_t* rgb, int w, int h, int compression) {
    check_arguments(rgb, w, h, "encode_png");
    std::vector<uint8_t> out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        throw Error("encode_png: cannot start libpng");
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw Error("encode_png: libpng failed");
    }
    png_set_write_fn(png, &out, append_png_bytes, nullptr);
    png_set_compression_level(png, compression < 0 ? 0 : (compression > 9 ? 9 : compression));
    // Sub filtering keeps most of the gain at a fraction of adaptive filtering's time.
    png_set_filter(png, 0, PNG_FILTER_SUB);
    png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h; ++y) png_write_row(png, const_cast<png_bytep>(rgb + size_t(y) * size_t(w) * 3));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return out;
}

RgbImage decode_rgb(std::span<const uint8_t> encoded) {
    RgbImage image;
    if (encoded.size() >= 8 && encoded[0] == 0x89 && encoded[1] == 'P') {
        png_image p;
        std::memset(&p, 0, sizeof p);
        p.version = PNG_IMAGE_VERSION;
        if (!png_image_begin_read_from_memory(&p, encoded.data(), encoded.size())) throw Error(std::string("decode PNG: ") + p.message);
        p.format = PNG_FORMAT_RGB;
        // No frame is larger (ImageSize); a header claiming more would make a tiny file allocate gigabytes.
        if (p.width > kMaxImageSide || p.height > kMaxImageSide) {
            png_image_free(&p);
            throw Error("decode PNG: image too large");
        }
        image.width = int(p.width);
        image.height = int(p.height);
        image.rgb.resize(PNG_IMAGE_SIZE(p));
        if (!png_image_finish_read(&p, nullptr, image.rgb.data(), 0, nullptr)) throw Error(std::string("decode PNG: ") + p.message);
        return image;
    }
    if (encoded.size() >= 4 && encoded[0] == 0xff && encoded[1] == 0xd8) {
        TurboHandle codec(tjInitDecompress());
        int subsampling = 0, colorspace = 0;
        if (tjDecompressHeader3(codec.handle, encoded.data(), (unsigned long)encoded.size(), &image.width, &image.height,
                                &subsampling, &colorspace) != 0)
            throw Error(std::string("decode JPEG: ") + tjGetErrorStr2(codec.handle));
        if (image.width > int(kMaxImageSide) || image.height > int(kMaxImageSide)) throw Error("decode JPEG: image too large");
        image.rgb.resize(size_t(image.width) * size_t(image.height) * 3);
        if (tjDecompress2(codec.handle, encoded.data(), (unsigned long)encoded.size(), image.rgb.data(), image.width, 0,
                          image.height, TJPF_RGB, TJFLAG_FASTDCT) != 0)
            throw Error(std::string("decode JPEG: ") + tjGetErrorStr2(codec.handle));
        return image;
    }
    throw Error("decode: neither a JPEG nor a PNG file");
}

namespace {

std::string hex2(unsigned v) {
    static const char* digits = "0123456789abcdef";
    return std::string("0x") + digits[(v >> 4) & 15] + digits[v & 15];
}

std::string size_text(uint32_t w, uint32_t h) { return std::to_string(w) + "x" + std::to_string(h); }

// Marker segments up to each scan, the scans' entropy-coded data, the end marker (see the header).
std::string jpeg_problem(std::span<const uint8_t> b, uint32_t width, uint32_t height) {
    const size_t n = b.size();
    if (n < 4 || b[0] != 0xff || b[1] != 0xd8) return "no JPEG start marker";
    bool frame = false, tables = false, scan = false;
    size_t i = 2;
    for (;;) {
        if (i >= n) return "the JPEG ends without its end marker";
        if (b[i] != 0xff) return "the JPEG has stray bytes at offset " + std::to_string(i);
        while (i < n && b[i] == 0xff) ++i;  // fill bytes
        if (i >= n) return "the JPEG ends inside a marker";
        const uint8_t marker = b[i++];
        if (marker == 0xd9) {
            if (!scan) return "the JPEG ends before any scan";
            if (i != n) return "the JPEG has " + std::to_string(n - i) + " bytes after its end marker";
            return "";
        }
        if (marker == 0x00 || marker == 0x01 || marker == 0xd8 || (marker >= 0xd0 && marker <= 0xd7))
            return "the JPEG has marker " + hex2(marker) + " out of place at offset " + std::to_string(i - 1);
        if (i + 2 > n) return "the JPEG ends inside a segment's length";
        const size_t length = size_t(b[i]) << 8 | b[i + 1];
        if (length < 2 || i + length > n) return "a JPEG segment (" + hex2(marker) + ") runs past the end of the file";
        const uint8_t* s = b.data() + i + 2;
        const size_t sl = length - 2;
        i += length;
        if (marker == 0xc0 || marker == 0xc1 || marker == 0xc2) {
            if (frame) return "the JPEG has more than one frame header";
            if (sl < 6) return "the JPEG's frame header is short";
            const unsigned precision = s[0], h = unsigned(s[1]) << 8 | s[2], w = unsigned(s[3]) << 8 | s[4], components = s[5];
            if (precision != 8) return "the JPEG has " + std::to_string(precision) + "-bit samples, not 8";
            if (components != 1 && components != 3) return "the JPEG has " + std::to_string(components) + " components, not 1 or 3";
            if (sl != 6 + 3 * components) return "the JPEG's frame header has the wrong length";
            for (unsigned c = 0; c < components; ++c) {
                const unsigned hv = s[6 + 3 * c + 1], table = s[6 + 3 * c + 2];
                if ((hv >> 4) < 1 || (hv >> 4) > 4 || (hv & 15) < 1 || (hv & 15) > 4 || table > 3)
                    return "the JPEG's frame header has a bad component";
            }
            if (w != width || h != height) return "the header says " + size_text(width, height) + ", the jpeg is " + size_text(w, h);
            frame = true;
        } else if (marker >= 0xc3 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) {
            return "the JPEG uses a coding other than Huffman baseline, extended or progressive (" + hex2(marker) + ")";
        } else if (marker == 0xdb) {  // quantisation tables: (precision, id), then 64 bytes or 64 words each
            size_t at = 0;
            while (at < sl) {
                const unsigned pq = s[at] >> 4, tq = s[at] & 15;
                const size_t size = 1 + (pq ? 128 : 64);
                if (pq > 1 || tq > 3 || at + size > sl) return "the JPEG has a malformed quantisation table";
                at += size;
            }
            if (sl == 0) return "the JPEG has an empty quantisation segment";
            tables = true;
        } else if (marker == 0xc4) {  // Huffman tables: (class, id), 16 counts, the values
            size_t at = 0;
            while (at < sl) {
                if (at + 17 > sl || (s[at] >> 4) > 1 || (s[at] & 15) > 3) return "the JPEG has a malformed Huffman table";
                size_t values = 0;
                for (int k = 1; k <= 16; ++k) values += s[at + size_t(k)];
                if (values > 256 || at + 17 + values > sl) return "the JPEG has a malformed Huffman table";
                at += 17 + values;
            }
            if (sl == 0) return "the JPEG has an empty Huffman segment";
        } else if (marker == 0xda) {
            if (!frame) return "the JPEG has a scan before its frame header";
            if (!tables) return "the JPEG has a scan without quantisation tables";
            if (sl < 1 || s[0] < 1 || s[0] > 4 || sl != 1 + 2 * size_t(s[0]) + 3) return "the JPEG has a malformed scan header";
            // Entropy-coded data: 0xff only as a stuffed 0xff00 or a restart marker, up to the next marker.
            const size_t start = i;
            for (;;) {
                const void* ff = i < n ? std::memchr(b.data() + i, 0xff, n - i) : nullptr;
                if (!ff) return "the JPEG ends inside a scan";
                i = size_t(static_cast<const uint8_t*>(ff) - b.data());
                if (i + 1 >= n) return "the JPEG ends inside a scan";
                const uint8_t next = b[i + 1];
                if (next == 0x00 || (next >= 0xd0 && next <= 0xd7)) {
                    i += 2;
                    continue;
                }
                break;  // a marker (or fill bytes before one)
            }
            if (i == start) return "the JPEG has a scan without data";
            scan = true;
        }
        // APPn, COM, DRI, DNL and the rest: their length was checked; nothing in them is used.
    }
}

uint32_t crc32_of(const uint8_t* data, size_t size) { return uint32_t(crc32(0L, data, uInt(size))); }

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

std::string png_problem(std::span<const uint8_t> b, uint32_t width, uint32_t height) {
    static const uint8_t signature[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
    const size_t n = b.size();
    if (n < 8 || std::memcmp(b.data(), signature, 8) != 0) return "no PNG signature";
    size_t i = 8;
    bool header = false, data = false, data_ended = false;
    for (;;) {
        if (i + 12 > n) return "the PNG ends without IEND";
        const uint32_t length = be32(b.data() + i);
        const uint8_t* type = b.data() + i + 4;
        if (length > 0x7fffffffu || n - i - 12 < length) return "a PNG chunk runs past the end of the file";
        for (int k = 0; k < 4; ++k)
            if (!((type[k] >= 'A' && type[k] <= 'Z') || (type[k] >= 'a' && type[k] <= 'z'))) return "the PNG has a chunk without a name";
        const std::string name(reinterpret_cast<const char*>(type), 4);
        const uint8_t* d = type + 4;
        if (crc32_of(type, 4 + size_t(length)) != be32(d + length)) return "the PNG's " + name + " chunk fails its CRC";
        i += 12 + size_t(length);
        if (!header && name != "IHDR") return "the PNG does not begin with IHDR";
        if (data && name != "IDAT") data_ended = true;
        if (name == "IHDR") {
            if (header) return "the PNG has two IHDR chunks";
            if (length != 13) return "the PNG's IHDR has the wrong length";
            const uint32_t w = be32(d), h = be32(d + 4);
            const unsigned depth = d[8], colour = d[9];
            if (depth != 8 || (colour != 0 && colour != 2 && colour != 4 && colour != 6))
                return "the PNG is not 8-bit grey, RGB or RGBA";
            if (d[10] != 0 || d[11] != 0 || d[12] > 1) return "the PNG has an unknown compression, filter or interlace method";
            if (w != width || h != height) return "the header says " + size_text(width, height) + ", the png is " + size_text(w, h);
            header = true;
        } else if (name == "IDAT") {
            if (data_ended) return "the PNG's IDAT chunks are not consecutive";
            if (!data) {
                if (length < 2) return "the PNG's image data is too short";
                const unsigned cmf = d[0], flg = d[1];
                if ((cmf & 15) != 8 || (cmf >> 4) > 7 || (cmf * 256 + flg) % 31 != 0 || (flg & 0x20))
                    return "the PNG's image data is not a zlib stream";
            }
            data = true;
        } else if (name == "IEND") {
            if (!data) return "the PNG has no image data";
            if (length != 0) return "the PNG's IEND is not empty";
            if (i != n) return "the PNG has " + std::to_string(n - i) + " bytes after IEND";
            return "";
        } else if (name != "PLTE" && type[0] >= 'A' && type[0] <= 'Z') {
            return "the PNG has an unknown critical chunk " + one_line(name);
        }
    }
}

}  // namespace

std::string encoded_image_problem(std::span<const uint8_t> bytes, std::string_view format, uint32_t width, uint32_t height,
                                  FrameCheck check) {
    std::string problem = format == "png" ? png_problem(bytes, width, height)
                          : format == "jpeg" ? jpeg_problem(bytes, width, height)
                                             : "unknown format";
    if (!problem.empty() || check == FrameCheck::structure) return problem;
    try {
        RgbImage image = decode_rgb(bytes);
        if (uint32_t(image.width) != width || uint32_t(image.height) != height) return "the image decodes to another size";
    } catch (const Error& e) {
        return one_line(e.what());
    }
    return "";
}

}  // namespace iris::net
