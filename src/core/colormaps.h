// The named colormaps of docs/SCENE.md ("Colormaps") as control points; internal to
// transfer_function.cpp.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace iris {

// Fills `points` with the colormap's control points (x, r, g, b), x ascending from 0 to 1, colours
// in [0, 1], meant for linear interpolation. Returns false, leaving `points` alone, for an unknown name.
bool colormap_lookup(const std::string& name, std::vector<std::array<float, 4>>& points);

}  // namespace iris
