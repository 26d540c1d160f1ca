// File readers on malformed input: each throws iris::Error naming the file, never allocates what
// a header merely claims. Regressions of fuzz/regressions/ (scripts/fuzz.sh).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "core/error.h"
#include "io/volume_io.h"

namespace iris {
namespace {

std::string write_file(const std::string& name, const std::string& bytes) {
    std::string path = testing::TempDir() + name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

std::string pfm_error(const std::string& bytes) {
    std::string path = write_file("iris_reader_test.pfm", bytes);
    int width = 0, height = 0;
    try {
        read_pfm(path, width, height);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// fuzz/regressions/pfm/gigapixel_header: 17 bytes claiming 388888888 x 12 pixels made read_pfm
// allocate 56 GB before finding the file truncated. (That input, lacking the whitespace after the
// scale, is now rejected as no PFM; with it, as truncated.)
TEST(Readers, PfmHeaderClaimingMoreThanTheFileHoldsIsRejectedBeforeAllocating) {
    EXPECT_NE(pfm_error("PF\n388888888 12-1").find("not a little-endian colour PFM"), std::string::npos);
    std::string e = pfm_error("PF\n388888888 12\n-1\n");
    EXPECT_NE(e.find("truncated"), std::string::npos) << e;
    e = pfm_error("PF\n2147483647 2147483647\n-1\n");
    EXPECT_NE(e.find("truncated"), std::string::npos) << e;
    EXPECT_NE(pfm_error("PF\n99999999999999999999 1\n-1\n").find("not a little-endian colour PFM"), std::string::npos);
    std::string pixel(12, '\0');
    EXPECT_EQ(pfm_error("PF\n1 1\n-1\n" + pixel), "");
    EXPECT_NE(pfm_error("PF\n2 1\n-1\n" + pixel).find("truncated"), std::string::npos);
}

}  // namespace
}  // namespace iris
