// What both openPMD targets ask of read_openpmd_mesh: an accepted record has 1 or 3 components of
// exactly cells.x * cells.y * cells.z values and the per-axis attributes of its 3 axes.
#pragma once

#include "core/error.h"
#include "fuzz.h"
#include "io/openpmd.h"

namespace iris::fuzz {

inline void read_and_check(const std::string& path) {
    for (const char* name : {"E", "rho"}) {
        try {
            OpenPMDMeshData d = read_openpmd_mesh(path, name);
            size_t cells = size_t(d.cells.x) * d.cells.y * d.cells.z;
            require(d.components.size() == 1 || d.components.size() == 3, "1 or 3 components");
            for (const auto& c : d.components) {
                require(c.values.size() == cells, "cells.x * cells.y * cells.z values");
                require(c.position.size() == 3, "a position per axis");
            }
            require(d.grid_spacing.size() == 3 && d.grid_global_offset.size() == 3, "per-axis grid");
            require(d.axis_labels.size() == 3, "three axis labels");
        } catch (const Error&) {
        }
    }
}

}  // namespace iris::fuzz
