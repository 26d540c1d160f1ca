// A regular decomposition of the global grid into px*py*pz bricks (docs/RENDERING.md,
// "The contract"), and the order in which their images must be blended: a k-d tree traversal over
// the split planes, near side first, which is correct for axis-aligned boxes under perspective and
// orthographic views.
#pragma once

#include <vector>

#include "core/camera.h"
#include "render/field.h"

namespace iris {

struct Decomposition {
    Int3 bricks{1, 1, 1};
    int count() const { return bricks.x * bricks.y * bricks.z; }
};

// Brick `rank` (x fastest) of the decomposition: cells [i*n/p, (i+1)*n/p) per axis.
Brick brick_of(Grid grid, Decomposition decomposition, int rank);
Int3 brick_coordinates(Decomposition decomposition, int rank);

// The ranks front to back as seen from the camera.
std::vector<int> visibility_order(Grid grid, Decomposition decomposition, const CameraFrame& camera);

}  // namespace iris
