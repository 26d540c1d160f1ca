#include "net/image_codec.h"

#include <png.h>
#include <turbojpeg.h>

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

}  // namespace iris::net
