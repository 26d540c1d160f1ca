// A ParaView colormap preset as exported by ParaView (one object or the usual array of them),
// imported through {"paraview": PRESET}. Same property as transfer_function.
#define IRIS_FUZZ_PARAVIEW
#include "transfer_function.cpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        std::string document = "{\"paraview\": " + iris::fuzz::text(data, size) + "\n}";
        iris::fuzz::check_table(iris::parse_transfer_function(document, "transfer_function"));
    } catch (const iris::Error&) {
    }
    return 0;
}
