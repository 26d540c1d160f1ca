#include <cmath>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "io/volume_io.h"

namespace iris {

namespace {

int components_of_file(const std::string& path, Int3 cells, std::ifstream& in) {
    in.open(path, std::ios::binary | std::ios::ate);
    if (!in) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
    long long bytes = in.tellg();
    long long count = (long long)cells.x * cells.y * cells.z;
    if (cells.x < 1 || cells.y < 1 || cells.z < 1) throw Error(path + ": dimensions must be positive");
    if (bytes == count * 4) return 1;
    if (bytes == count * 12) return 3;
    throw Error(path + ": " + std::to_string(bytes) + " bytes, but " + std::to_string(cells.x) + "x" +
                std::to_string(cells.y) + "x" + std::to_string(cells.z) + " float32 cells need " +
                std::to_string(count * 4) + " (scalar) or " + std::to_string(count * 12) + " (vector)");
}

void check_finite(const std::string& path, const std::vector<float>& values) {
    for (size_t i = 0; i < values.size(); ++i)
        if (!std::isfinite(values[i])) throw Error(path + ": non-finite value at element " + std::to_string(i));
}

}  // namespace

RawVolume read_raw(const std::string& path, Int3 cells) {
    return read_raw_region(path, cells, {0, 0, 0}, cells);
}

RawVolume read_raw_region(const std::string& path, Int3 cells, Int3 lo, Int3 extent) {
    std::ifstream in;
    RawVolume volume;
    volume.components = components_of_file(path, cells, in);
    volume.cells = extent;
    for (int a = 0; a < 3; ++a)
        if (lo[a] < 0 || extent[a] < 1 || lo[a] + extent[a] > cells[a]) throw Error(path + ": region outside the volume");
    int c = volume.components;
    volume.values.resize(size_t(extent.x) * extent.y * extent.z * c);
    for (int k = 0; k < extent.z; ++k)
        for (int j = 0; j < extent.y; ++j) {
            long long offset = ((long long)lo.x + (long long)cells.x * ((lo.y + j) + (long long)cells.y * (lo.z + k))) * c;
            in.seekg(offset * 4);
            char* row = reinterpret_cast<char*>(volume.values.data() + (size_t(extent.x) * (j + size_t(extent.y) * k)) * c);
            in.read(row, std::streamsize(extent.x) * c * 4);
            if (!in) throw Error(path + ": read failed");
        }
    check_finite(path, volume.values);
    return volume;
}

void write_raw(const std::string& path, const std::vector<float>& values) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * 4));
    if (!out) throw Error(path + ": cannot write");
}

}  // namespace iris
