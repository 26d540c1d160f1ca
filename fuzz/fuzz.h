// Shared by the fuzz targets: input as text or as a file, and a check that aborts (a "crash" to
// libFuzzer) when a property every accepted input must have does not hold.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace iris::fuzz {

inline std::string text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

inline void require(bool ok, const char* property) {
    if (!ok) {
        std::fprintf(stderr, "fuzz: property violated: %s\n", property);
        std::abort();
    }
}

// The readers under test take paths: the input goes to a file of this process's own (in memory
// where /dev/shm exists), rewritten for every input.
struct ScratchFile {
    std::string path;
    ~ScratchFile() {
        if (!path.empty()) std::remove(path.c_str());
    }
};

inline std::string as_file(const uint8_t* data, size_t size, const char* suffix) {
    static ScratchFile file;  // removed when the process exits normally
    if (file.path.empty())
        file.path = std::string(access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") + "/iris_fuzz_" +
                    std::to_string(getpid()) + suffix;
    std::ofstream(file.path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
    return file.path;
}

}  // namespace iris::fuzz
