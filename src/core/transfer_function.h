// Transfer functions (docs/SCENE.md, "Transfer functions"): a colormap with an opacity curve, a
// table, or a ParaView preset, all baked into one table of unpremultiplied (R, G, B, A) over v in
// [0, 1]. A is the opacity of a slab one reference length thick (docs/RENDERING.md,
// "The contract"); the renderer turns it into extinction and pre-integrates it.
#pragma once

#include <string>
#include <vector>

#include "core/vec.h"

namespace iris {

// Entries of a baked table, evenly spaced: entry i is the value at v = i / (kTransferTableSize - 1).
// 4096 is the largest table docs/SCENE.md allows, so a {"table": ...} input is reproduced exactly when
// its size divides evenly and within linear-interpolation error otherwise.
constexpr int kTransferTableSize = 4096;

struct TransferFunction {
    std::vector<Vec4> table;  // kTransferTableSize entries, unpremultiplied RGB and opacity A
    std::string spec_json;    // the document it was made from, echoed back in scene JSON
};

// Parses a transfer-function document (a JSON text). `key` names it in error messages, e.g.
// "sources[0].transfer_function". Throws iris::Error naming the offending key on bad input.
TransferFunction parse_transfer_function(const std::string& json_text, const std::string& key);

// Grayscale colour with a linear opacity ramp from 0 to 1.
TransferFunction default_transfer_function();

// The colormap names docs/SCENE.md lists ("Colormaps": red-green, temperature, two-hue, viridis,
// inferno, magma, plasma, cividis, cool-warm, grayscale).
std::vector<std::string> colormap_names();

// Linear interpolation in a baked table at v (clamped to [0, 1]).
Vec4 sample_transfer_function(const TransferFunction& tf, float v);

}  // namespace iris
