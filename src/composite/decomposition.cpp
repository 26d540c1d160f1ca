#include "composite/decomposition.h"

#include <algorithm>
#include <cstdlib>

#include "core/error.h"

namespace iris {

Int3 brick_coordinates(Decomposition d, int rank) {
    return {rank % d.bricks.x, (rank / d.bricks.x) % d.bricks.y, rank / (d.bricks.x * d.bricks.y)};
}

Brick brick_of(Grid grid, Decomposition d, int rank) {
    if (rank < 0 || rank >= d.count()) throw Error("brick_of: rank outside the decomposition");
    Int3 c = brick_coordinates(d, rank);
    Brick b;
    for (int a = 0; a < 3; ++a) {
        long long n = grid.cells[a], p = d.bricks[a];
        b.lo[a] = int(c[a] * n / p);
        b.hi[a] = int((c[a] + 1) * n / p);
    }
    return b;
}

std::vector<int> visibility_order(Grid grid, Decomposition d, const CameraFrame& camera) {
    // Per axis, a brick's rank is how many split planes lie between it and the viewer. Visiting the
    // near slab of the first axis wholly before the next is the k-d traversal, so sorting by the
    // ranks lexicographically is a valid front-to-back order.
    auto axis_rank = [&](int axis, int index) {
        int p = d.bricks[axis];
        if (camera.orthographic) {
            float dir = camera.forward[axis];
            return dir >= 0 ? index : p - 1 - index;
        }
        float e = (camera.position[axis] - grid.origin[axis]) / grid.spacing[axis];
        long long n = grid.cells[axis];
        int inside = 0;  // the slab holding the camera (clamped to the end slabs)
        while (inside < p - 1 && e >= float((inside + 1) * n / p)) ++inside;
        return std::abs(index - inside);
    };
    std::vector<int> order(d.count());
    for (int r = 0; r < d.count(); ++r) order[r] = r;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        Int3 ca = brick_coordinates(d, a), cb = brick_coordinates(d, b);
        for (int axis = 0; axis < 3; ++axis) {
            int ra = axis_rank(axis, ca[axis]), rb = axis_rank(axis, cb[axis]);
            if (ra != rb) return ra < rb;
        }
        return false;
    });
    return order;
}

}  // namespace iris
