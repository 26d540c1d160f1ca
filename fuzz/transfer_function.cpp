// Transfer-function documents (docs/SCENE.md, "Transfer functions"): colormap, points, table, or
// ParaView preset. Property: an accepted document bakes into a full table of finite colours and
// opacities in [0, 1].
#include <cmath>

#include "core/error.h"
#include "core/transfer_function.h"
#include "fuzz.h"

namespace iris::fuzz {

void check_table(const TransferFunction& tf) {
    require(tf.table.size() == size_t(kTransferTableSize), "a full table");
    for (const Vec4& e : tf.table)
        for (float v : {e.x, e.y, e.z, e.w}) require(std::isfinite(v) && v >= 0 && v <= 1, "entries in [0, 1]");
}

}  // namespace iris::fuzz

#ifndef IRIS_FUZZ_PARAVIEW
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        iris::fuzz::check_table(iris::parse_transfer_function(iris::fuzz::text(data, size), "transfer_function"));
    } catch (const iris::Error&) {
    }
    return 0;
}
#endif
