// One test binary for both backends: IRIS_TEST_BACKEND=cuda runs every test on the GPU (ctest label
// gpu). Without a GPU that run exits 77, which ctest reports as skipped, never as passed.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "exec/device.h"
#include "test_support.h"

namespace iris::test {
Backend backend() {
    const char* name = std::getenv("IRIS_TEST_BACKEND");
    return name && std::string(name) == "cuda" ? Backend::cuda : Backend::cpu;
}
}  // namespace iris::test

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    const char* name = std::getenv("IRIS_TEST_BACKEND");
    if (name && std::string(name) == "cuda" && !iris::cuda_available()) {
        std::printf("IRIS_TEST_BACKEND=cuda but no CUDA device is available: skipping\n");
        return 77;
    }
    std::printf("backend: %s (%s)\n", iris::backend_name(iris::test::backend()),
                iris::device_name(iris::test::backend()).c_str());
    return RUN_ALL_TESTS();
}
