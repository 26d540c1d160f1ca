// Portable Float Map images (what iris-render writes and the image tests read back). Property: an
// accepted file gives width * height pixels.
#include "core/error.h"
#include "fuzz.h"
#include "io/volume_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace iris;
    std::string path = fuzz::as_file(data, size, ".pfm");
    try {
        int width = 0, height = 0;
        std::vector<Vec3> pixels = read_pfm(path, width, height);
        fuzz::require(width > 0 && height > 0 && pixels.size() == size_t(width) * height, "width * height pixels");
    } catch (const Error&) {
    }
    return 0;
}
