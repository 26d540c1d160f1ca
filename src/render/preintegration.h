// Pre-integration (Engel et al. 2001): for every pair (front value, back value) of a segment whose
// value varies linearly between them, the emission-absorption integral over one sample step, so that
// a step of half a cell loses nothing to a finer one wherever the value is linear between samples.
#pragma once

#include "core/vec.h"
#include "exec/device.h"

namespace iris {

// Fills `table` (size*size entries, in the backend's memory; entry [back*size + front]) with the
// premultiplied colour (x, y, z) and the optical depth tau (w) of a segment `segment_length`
// reference lengths long, from the transfer table (kTransferTableSize entries, backend memory).
// One thread per entry, the same code on CPU and GPU.
void build_preintegration_table(Backend backend, const Vec4* transfer, int size, float segment_length, Vec4* table);

}  // namespace iris
