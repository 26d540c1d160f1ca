// Rays of a pixel (docs/RENDERING.md, "The contract"): a pinhole perspective camera or an
// orthographic one. t is measured in world units from the camera (its position, or for orthographic
// views its image plane).
#pragma once

#include "core/scene.h"
#include "core/vec.h"

namespace iris {

struct CameraFrame {
    Vec3 position, forward, right, up;
    float tan_half_fov = 0.4142f;
    float half_height = 0.5f;  // orthographic half image height in world units
    bool orthographic = false;
    int width = 1, height = 1;
};

inline CameraFrame make_camera_frame(const CameraSpec& c, int width, int height) {
    CameraFrame f;
    f.position = c.position;
    f.forward = normalize(c.focus - c.position);
    f.right = normalize(cross(f.forward, c.up));
    f.up = cross(f.right, f.forward);
    f.tan_half_fov = tanf(c.fov_y_deg * 3.14159265358979f / 360.0f);
    f.half_height = 0.5f * c.ortho_height;
    f.orthographic = c.orthographic;
    f.width = width;
    f.height = height;
    return f;
}

struct Ray {
    Vec3 origin, direction;  // direction has unit length
};

IRIS_CPU_GPU inline Ray camera_ray(const CameraFrame& f, int px, int py) {
    float aspect = float(f.width) / float(f.height);
    float sx = 2.0f * (px + 0.5f) / f.width - 1.0f;
    float sy = 1.0f - 2.0f * (py + 0.5f) / f.height;
    if (f.orthographic) {
        Vec3 origin = f.position + f.right * (sx * f.half_height * aspect) + f.up * (sy * f.half_height);
        return {origin, f.forward};
    }
    Vec3 d = f.forward + f.right * (sx * f.tan_half_fov * aspect) + f.up * (sy * f.tan_half_fov);
    return {f.position, normalize(d)};
}

}  // namespace iris
