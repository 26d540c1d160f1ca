// The functor chain of a source ("length | mul(2) | add(-1)", docs/SCENE.md "Sources"), as a
// steering message may set it. Properties: an accepted chain has at most kMaxExpressionOps
// operations, and applying it to any value is defined behaviour (UBSan watches the float-to-int and
// enum paths).
#include "core/error.h"
#include "fuzz.h"
#include "render/field.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace iris;
    try {
        Expression e = parse_expression(fuzz::text(data, size), "sources[0].expression");
        fuzz::require(e.count >= 0 && e.count <= kMaxExpressionOps, "at most kMaxExpressionOps operations");
        for (int components : {1, 3}) {
            try {
                validate_expression(e, components, "sources[0].expression");
                const float values[3] = {-2.5f, 0.0f, 1e30f};
                volatile float out = apply_expression(e, values, components);
                (void)out;
            } catch (const Error&) {
            }
        }
    } catch (const Error&) {
    }
    return 0;
}
