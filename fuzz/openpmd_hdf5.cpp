// openPMD files as raw bytes: libhdf5's own parsing of the container, then read_openpmd_mesh.
// Not run in CI: libhdf5 1.10 (Debian) is not instrumented and crashes on malformed files within
// seconds (fuzz/hdf5-crashes/, docs/SECURITY.md), so the reader is for trusted files only. The
// openpmd target fuzzes Iris's own reading of well-formed HDF5 files instead.
#include "openpmd_read.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    iris::fuzz::read_and_check(iris::fuzz::as_file(data, size, ".h5"));
    return 0;
}
