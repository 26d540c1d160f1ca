#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/volume_io.h"

namespace iris {

void write_pfm(const std::string& path, int width, int height, const std::vector<Vec3>& pixels) {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
    out << "PF\n" << width << " " << height << "\n-1.0\n";
    std::vector<float> row(size_t(width) * 3);
    for (int y = height - 1; y >= 0; --y) {  // bottom row first
        for (int x = 0; x < width; ++x) {
            const Vec3& c = pixels[size_t(y) * width + x];
            row[3 * x] = c.x;
            row[3 * x + 1] = c.y;
            row[3 * x + 2] = c.z;
        }
        out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * 4));
    }
    if (!out) throw Error(path + ": write failed");
}

std::vector<Vec3> read_pfm(const std::string& path, int& width, int& height) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
    std::string magic;
    double scale = 0;
    in >> magic >> width >> height >> scale;
    in.get();
    if (!in || magic != "PF" || width < 1 || height < 1 || scale >= 0)
        throw Error(path + ": not a little-endian colour PFM");
    // The header's size before allocating it: a few bytes may claim gigapixels.
    std::streamoff start = in.tellg();
    in.seekg(0, std::ios::end);
    std::streamoff available = in.tellg() - start;
    in.seekg(start);
    unsigned long long needed = 12ULL * (unsigned long long)width * (unsigned long long)height;
    if (!in || (unsigned long long)available < needed)
        throw Error(path + ": truncated (" + std::to_string(width) + "x" + std::to_string(height) + " pixels need " +
                    std::to_string(needed) + " bytes, the file has " + std::to_string(available) + ")");
    std::vector<Vec3> pixels(size_t(width) * height);
    std::vector<float> row(size_t(width) * 3);
    for (int y = height - 1; y >= 0; --y) {
        in.read(reinterpret_cast<char*>(row.data()), std::streamsize(row.size() * 4));
        if (!in) throw Error(path + ": truncated");
        for (int x = 0; x < width; ++x) pixels[size_t(y) * width + x] = {row[3 * x], row[3 * x + 1], row[3 * x + 2]};
    }
    return pixels;
}

}  // namespace iris
