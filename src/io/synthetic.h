// Built-in example volumes, so that the tools, tests and benchmarks need no data files.
#pragma once

#include <string>
#include <vector>

#include "core/vec.h"
#include "exec/device.h"

namespace iris {

// "wake": a laser-wakefield-like scene along y (the laser axis): a laser pulse, the plasma bubble's
//         dense shell and its accelerating field. Fields "E" (3-vector), "J" (3-vector), "density".
// "blobs": a smooth random volume (a sum of Gaussians of random centres, widths and heights), scalar
//          field "density"; `seed` picks the volume.
std::vector<std::string> example_names();
std::vector<std::string> example_fields(const std::string& example);
// Values of `field` of `example` over `cells` (x fastest; 3 per cell for vector fields).
std::vector<float> make_example(const std::string& example, const std::string& field, Int3 cells, unsigned seed = 1);
int example_components(const std::string& example, const std::string& field);

// The cells [lo, lo + extent) of a field of an example over `cells`, computed where they will be used
// (one thread per cell) into `out`, backend memory of extent-many cells times the components.
void fill_example(Backend backend, const std::string& example, const std::string& field, Int3 cells, Int3 lo,
                  Int3 extent, float* out, unsigned seed = 1);

}  // namespace iris
