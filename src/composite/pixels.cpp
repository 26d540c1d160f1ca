#include "composite/pixels.h"

#include <cmath>
#include <cstring>

#include "core/error.h"

namespace iris {

PixelLayout pixel_layout(Mode mode, int depth_source) {
    PixelLayout l;
    l.mode = mode;
    l.depth_source = depth_source;
    if (mode == Mode::alpha) {
        l.floats_per_pixel = l.colour_channels = 4;
    } else if (mode == Mode::iso) {
        l.floats_per_pixel = 5;
        l.colour_channels = 4;
    } else {
        l.floats_per_pixel = 3;
        l.colour_channels = 0;
    }
    return l;
}

void fill_empty(const PixelLayout& l, float* d, long long count) {
    for (long long i = 0; i < count; ++i, d += l.floats_per_pixel) {
        if (l.mode == Mode::mip) {
            d[0] = d[1] = -1.0f;
            d[2] = INFINITY;
        } else {
            d[0] = d[1] = d[2] = d[3] = 0.0f;
            if (l.mode == Mode::iso) d[4] = INFINITY;
        }
    }
}

bool is_active(const PixelLayout& l, const float* d) {
    if (l.mode == Mode::mip) return d[0] >= 0 || d[1] >= 0;
    if (l.mode == Mode::iso) return std::isfinite(d[4]);
    return d[3] != 0 || d[0] != 0 || d[1] != 0 || d[2] != 0;
}

void blend_behind(const PixelLayout& l, float* f, const float* b, long long count) {
    const int r = l.floats_per_pixel;
    for (long long i = 0; i < count; ++i, f += r, b += r) {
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
}

PixelRecords::PixelRecords(LocalImage&& image)
    : layout(pixel_layout(image.mode, image.depth_source)), width(image.width), height(image.height) {
    long long n = pixels();
    if (layout.mode == Mode::alpha) {  // premultiplied RGBA (four floats a pixel) is already the record
        image_ = std::move(image);
        base_ = reinterpret_cast<float*>(image_.rgba.data());
        return;
    }
    data_.resize(size_t(n) * layout.floats_per_pixel);
    base_ = data_.data();
    float* d = base_;
    for (long long i = 0; i < n; ++i, d += layout.floats_per_pixel) {
        if (layout.mode == Mode::mip) {
            d[0] = image.maximum[2 * i];
            d[1] = image.maximum[2 * i + 1];
            d[2] = image.depth[i];
            continue;
        }
        d[0] = image.rgba[i].x;
        d[1] = image.rgba[i].y;
        d[2] = image.rgba[i].z;
        d[3] = image.rgba[i].w;
        d[4] = image.depth[i];
    }
}

LocalImage image_from_records(const PixelLayout& layout, int width, int height, const float* records) {
    LocalImage image;
    image.width = width;
    image.height = height;
    image.mode = layout.mode;
    image.depth_source = layout.depth_source;
    long long n = (long long)width * height;
    image.rgba.resize(n);
    image.depth.assign(n, INFINITY);
    if (layout.mode == Mode::alpha) {
        std::memcpy(static_cast<void*>(image.rgba.data()), records, size_t(n) * sizeof(Vec4));
        return image;
    }
    if (layout.mode == Mode::mip) image.maximum.resize(2 * n);
    const float* d = records;
    for (long long i = 0; i < n; ++i, d += layout.floats_per_pixel) {
        if (layout.mode == Mode::mip) {
            image.rgba[i] = {0, 0, 0, 0};
            image.maximum[2 * i] = d[0];
            image.maximum[2 * i + 1] = d[1];
            image.depth[i] = d[2];
        } else {
            image.rgba[i] = {d[0], d[1], d[2], d[3]};
            image.depth[i] = d[4];
        }
    }
    return image;
}

// IEEE 754 binary16, round to nearest even; values here are colours in [0, 1].
uint16_t float_to_half(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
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

float half_to_float(uint16_t h) {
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
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
}

namespace {

struct Header {
    int64_t lo, hi;
    int32_t runs;
    uint8_t half, reserved[3];
};

template <typename T>
void put(std::vector<uint8_t>& out, const T& value) {
    size_t at = out.size();
    out.resize(at + sizeof(T));
    std::memcpy(out.data() + at, &value, sizeof(T));
}

template <typename T>
T take(const std::vector<uint8_t>& in, size_t& at) {
    if (at + sizeof(T) > in.size()) throw Error("compositor: truncated pixel message");
    T value;
    std::memcpy(&value, in.data() + at, sizeof(T));
    at += sizeof(T);
    return value;
}

}  // namespace

void encode_pixels(const PixelLayout& layout, const float* records, long long lo, long long hi,
                   const CompositeOptions& options, std::vector<uint8_t>& out, CompositeStats& stats) {
    const int r = layout.floats_per_pixel;
    auto active = [&](long long i) { return is_active(layout, records + size_t(i - lo) * r); };
    out.clear();
    std::vector<std::pair<int32_t, int32_t>> runs;  // (offset from lo, length)
    if (options.sparse) {
        for (long long i = lo; i < hi;) {
            while (i < hi && !active(i)) ++i;
            long long start = i;
            while (i < hi && active(i)) ++i;
            if (i > start) runs.emplace_back(int32_t(start - lo), int32_t(i - start));
        }
    } else if (hi > lo) {
        runs.emplace_back(0, int32_t(hi - lo));
    }
    bool half = options.format == PixelFormat::float16 && layout.colour_channels > 0;
    long long active_pixels = 0;
    for (auto& run : runs) active_pixels += run.second;
    out.reserve(sizeof(Header) + runs.size() * 8 + size_t(active_pixels) * r * 4);
    put(out, Header{lo, hi, int32_t(runs.size()), uint8_t(half), {0, 0, 0}});
    for (auto& run : runs) {
        put(out, run.first);
        put(out, run.second);
    }
    size_t at = out.size();
    out.resize(at + size_t(active_pixels) * r * (half ? 2 : 4) + (half ? size_t(active_pixels) * (r - layout.colour_channels) * 2 : 0));
    uint8_t* write = out.data() + at;
    for (auto& run : runs) {
        const float* d = records + size_t(run.first) * r;
        if (!half) {
            std::memcpy(write, d, size_t(run.second) * r * 4);
            write += size_t(run.second) * r * 4;
            continue;
        }
        for (long long i = 0; i < run.second; ++i, d += r)
            for (int c = 0; c < r; ++c) {
                if (c < layout.colour_channels) {
                    uint16_t h = float_to_half(d[c]);
                    std::memcpy(write, &h, 2);
                    write += 2;
                } else {
                    std::memcpy(write, &d[c], 4);
                    write += 4;
                }
            }
    }
    out.resize(size_t(write - out.data()));
    stats.bytes_sent += (long long)out.size();
    stats.bytes_dense += (hi - lo) * r * 4;
}

void decode_pixels(const std::vector<uint8_t>& message, const PixelLayout& layout, float* records, long long lo,
                   long long hi) {
    size_t at = 0;
    Header h = take<Header>(message, at);
    if (h.lo != lo || h.hi != hi || h.runs < 0 || h.runs > hi - lo)
        throw Error("compositor: a pixel message for another region");
    std::vector<std::pair<int32_t, int32_t>> runs(h.runs);
    for (auto& run : runs) {
        run.first = take<int32_t>(message, at);
        run.second = take<int32_t>(message, at);
        if (run.first < 0 || run.second < 0 || lo + run.first + run.second > hi)
            throw Error("compositor: a pixel run outside its region");
    }
    const int r = layout.floats_per_pixel;
    for (auto& run : runs) {
        float* d = records + size_t(run.first) * r;
        if (!h.half) {
            size_t bytes = size_t(run.second) * r * 4;
            if (at + bytes > message.size()) throw Error("compositor: truncated pixel message");
            std::memcpy(d, message.data() + at, bytes);
            at += bytes;
            continue;
        }
        for (long long i = 0; i < run.second; ++i, d += r)
            for (int c = 0; c < r; ++c)
                d[c] = c < layout.colour_channels ? half_to_float(take<uint16_t>(message, at)) : take<float>(message, at);
    }
    if (at != message.size()) throw Error("compositor: trailing bytes in a pixel message");
}

void receive_message(MPI_Comm comm, int source, int tag, std::vector<uint8_t>& message) {
    MPI_Status status;
    MPI_Probe(source, tag, comm, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    message.resize(size_t(count));
    MPI_Recv(message.data(), count, MPI_BYTE, source, tag, comm, MPI_STATUS_IGNORE);
}

}  // namespace iris
