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
    for (long long i = 0; i < count; ++i, d += l.floats_per_pixel) record_empty(l, d);
}

bool is_active(const PixelLayout& l, const float* d) { return record_active(l, d); }

void blend_behind(const PixelLayout& l, float* f, const float* b, long long count) {
    const int r = l.floats_per_pixel;
    for (long long i = 0; i < count; ++i, f += r, b += r) record_blend_behind(l, f, b);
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

namespace {

template <typename T>
void put(std::vector<uint8_t>& out, const T& value) {
    size_t at = out.size();
    out.resize(at + sizeof(T));
    std::memcpy(out.data() + at, &value, sizeof(T));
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
    out.reserve(sizeof(WireHeader) + runs.size() * 8 + size_t(active_pixels) * wire_pixel_bytes(layout, half));
    put(out, WireHeader{lo, hi, int32_t(runs.size()), uint8_t(half), {0, 0, 0}});
    for (auto& run : runs) {
        put(out, run.first);
        put(out, run.second);
    }
    size_t at = out.size();
    out.resize(at + size_t(active_pixels) * wire_pixel_bytes(layout, half));
    uint8_t* write = out.data() + at;
    for (auto& run : runs) {
        const float* d = records + size_t(run.first) * r;
        if (!half) {
            std::memcpy(write, d, size_t(run.second) * r * 4);
            write += size_t(run.second) * r * 4;
            continue;
        }
        const int bytes = wire_pixel_bytes(layout, true);
        for (long long i = 0; i < run.second; ++i, d += r, write += bytes) write_wire_pixel(layout, true, d, write);
    }
    out.resize(size_t(write - out.data()));
    stats.bytes_sent += (long long)out.size();
    stats.bytes_dense += (hi - lo) * r * 4;
}

std::vector<std::pair<int32_t, int32_t>> read_wire_runs(const uint8_t* message, size_t size, const PixelLayout& layout,
                                                         long long lo, long long hi, WireHeader& h) {
    if (size < sizeof(WireHeader)) throw Error("compositor: truncated pixel message");
    std::memcpy(&h, message, sizeof h);
    if (h.lo != lo || h.hi != hi || h.runs < 0 || h.runs > hi - lo || h.half > 1)
        throw Error("compositor: a pixel message for another region");
    if (size < sizeof(WireHeader) + size_t(h.runs) * 8) throw Error("compositor: truncated pixel message");
    std::vector<std::pair<int32_t, int32_t>> runs(h.runs);
    long long pixels = 0, end = 0;
    for (int i = 0; i < h.runs; ++i) {
        std::memcpy(&runs[i].first, message + sizeof(WireHeader) + 8 * size_t(i), 4);
        std::memcpy(&runs[i].second, message + sizeof(WireHeader) + 8 * size_t(i) + 4, 4);
        if (runs[i].first < end || runs[i].second < 0 || lo + runs[i].first + runs[i].second > hi)
            throw Error("compositor: a pixel run outside its region");
        end = runs[i].first + runs[i].second;
        pixels += runs[i].second;
    }
    size_t expected = sizeof(WireHeader) + size_t(h.runs) * 8 + size_t(pixels) * wire_pixel_bytes(layout, h.half);
    if (size < expected) throw Error("compositor: truncated pixel message");
    if (size > expected) throw Error("compositor: trailing bytes in a pixel message");
    return runs;
}

void blend_message_behind(const std::vector<uint8_t>& message, const PixelLayout& layout, float* records, long long lo,
                          long long hi) {
    WireHeader h;
    auto runs = read_wire_runs(message.data(), message.size(), layout, lo, hi, h);
    const int r = layout.floats_per_pixel, bytes = wire_pixel_bytes(layout, h.half);
    const uint8_t* read = message.data() + sizeof(WireHeader) + runs.size() * 8;
    for (auto& run : runs) {
        float* d = records + size_t(run.first) * r;
        for (long long i = 0; i < run.second; ++i, d += r, read += bytes) {
            float back[5];
            if (h.half) read_wire_pixel(layout, true, read, back);
            else std::memcpy(back, read, size_t(r) * 4);
            record_blend_behind(layout, d, back);
        }
    }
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
