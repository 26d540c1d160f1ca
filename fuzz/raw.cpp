// Raw float32 volumes (docs/RENDERING.md, "The contract"), whole and by region. The first 12 bytes
// choose the dimensions and the region (small, so that the rest of the input is the file); the rest
// is the file. Property: an accepted file gives exactly the region's values, all finite.
#include <cmath>

#include "core/error.h"
#include "fuzz.h"
#include "io/volume_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace iris;
    if (size < 12) return 0;
    // Signed bytes: zero and negative dimensions and regions are inputs too.
    auto pick = [&](int i) { return int(int8_t(data[i])) % 9; };
    Int3 cells{pick(0), pick(1), pick(2)}, lo{pick(3), pick(4), pick(5)}, extent{pick(6), pick(7), pick(8)};
    std::string path = fuzz::as_file(data + 12, size - 12, ".raw");
    try {
        RawVolume v = data[9] & 1 ? read_raw(path, cells) : read_raw_region(path, cells, lo, extent);
        Int3 e = data[9] & 1 ? cells : extent;
        fuzz::require(v.components == 1 || v.components == 3, "1 or 3 components");
        fuzz::require(v.values.size() == size_t(e.x) * e.y * e.z * v.components, "the region's values");
        for (float x : v.values) fuzz::require(std::isfinite(x), "finite values");
    } catch (const Error&) {
    }
    return 0;
}
