// Files: raw float32 volumes (docs/RENDERING.md, "The contract") and the image formats iris-render
// writes (PFM, PNG).
#pragma once

#include <string>
#include <vector>

#include "core/vec.h"

namespace iris {

// A raw volume: float32 little-endian, x fastest, nx*ny*nz scalars or nx*ny*nz 3-vectors
// (interleaved x, y, z per cell), told apart by the file's size.
struct RawVolume {
    Int3 cells;
    int components = 1;
    std::vector<float> values;
};

// Reads the whole file. Throws iris::Error naming the file when it is missing, its size matches
// neither a scalar nor a vector field of these dimensions, or it holds a non-finite value.
RawVolume read_raw(const std::string& path, Int3 cells);

// Reads only the cells [lo, lo + extent) of a file of `cells` (a rank's brick and its guards).
RawVolume read_raw_region(const std::string& path, Int3 cells, Int3 lo, Int3 extent);

void write_raw(const std::string& path, const std::vector<float>& values);

// Portable Float Map, colour ("PF"), little-endian (scale -1), rows stored bottom to top.
// `pixels` are row 0 at the top.
void write_pfm(const std::string& path, int width, int height, const std::vector<Vec3>& pixels);
std::vector<Vec3> read_pfm(const std::string& path, int& width, int& height);

// 8-bit RGB PNG storing round(255 c) of each linear colour clamped to [0, 1], no gamma
// (docs/RENDERING.md, "The contract").
void write_png(const std::string& path, int width, int height, const std::vector<Vec3>& pixels);
std::vector<Vec3> read_png(const std::string& path, int& width, int& height);

}  // namespace iris
