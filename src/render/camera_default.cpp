#include <cmath>

#include "render/renderer.h"

namespace iris {

CameraSpec default_camera(Grid grid, float fov_y_deg) {
    Box box = grid_box(grid);
    Vec3 centre = (box.lo + box.hi) * 0.5f;
    float radius = 0.5f * length(box.hi - box.lo);
    // Far enough that the bounding sphere fits the vertical field of view.
    float distance = radius / std::sin(fov_y_deg * 3.14159265f / 360.0f);
    Vec3 direction = normalize(Vec3{0.55f, 0.6f, 1.0f});
    CameraSpec camera;
    camera.position = centre + direction * distance;
    camera.focus = centre;
    camera.up = {0, 1, 0};
    camera.fov_y_deg = fov_y_deg;
    return camera;
}

}  // namespace iris
