#include <cmath>

#include "core/camera.h"
#include "render/renderer.h"

namespace iris {

CameraSpec framing_camera(Grid grid, Vec3 direction, Vec3 up, int width, int height, float fill, float fov_y_deg) {
    Box box = grid_box(grid);
    Vec3 centre = (box.lo + box.hi) * 0.5f;
    direction = normalize(direction);
    CameraSpec camera;
    camera.focus = centre;
    camera.up = up;
    camera.fov_y_deg = fov_y_deg;
    // The largest extent of the box's corners on the image, in units of the half image (1 = border).
    auto extent_at = [&](float distance) {
        camera.position = centre + direction * distance;
        CameraFrame f = make_camera_frame(camera, width, height);
        float aspect = float(width) / float(height), reach = 0;
        for (int c = 0; c < 8; ++c) {
            Vec3 corner{(c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y, (c & 4) ? box.hi.z : box.lo.z};
            Vec3 d = corner - f.position;
            float depth = dot(d, f.forward);
            if (depth <= 0) return INFINITY;
            reach = std::fmax(reach, std::fabs(dot(d, f.right)) / (depth * f.tan_half_fov * aspect));
            reach = std::fmax(reach, std::fabs(dot(d, f.up)) / (depth * f.tan_half_fov));
        }
        return reach;
    };
    float near = 1e-3f * length(box.hi - box.lo), far = 1e3f * length(box.hi - box.lo);
    for (int i = 0; i < 60; ++i) {  // reach falls with distance: bisect for reach == fill
        float middle = std::sqrt(near * far);
        if (extent_at(middle) > fill) near = middle;
        else far = middle;
    }
    camera.position = centre + direction * far;
    return camera;
}

CameraSpec default_camera(Grid grid, int width, int height, float fov_y_deg) {
    // The thesis's chapter 7 view: oblique, from above, the longest axis across the screen.
    Box box = grid_box(grid);
    Vec3 size = box.hi - box.lo;
    int longest = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
    int up_axis = longest == 1 ? 2 : 1;
    int side = 3 - longest - up_axis;
    Vec3 up{0, 0, 0}, direction{0, 0, 0};
    up[up_axis] = 1;
    direction[side] = 0.8f;
    direction[up_axis] = 0.55f;
    direction[longest] = 0.35f;
    return framing_camera(grid, direction, up, width, height, 0.9f, fov_y_deg);
}

}  // namespace iris
