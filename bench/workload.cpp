#include "bench/workload.h"

#include <algorithm>

#include "render/raycast.h"
#include "render/renderer.h"

namespace iris {

CameraSpec filling_camera(Grid grid, int width, int height) {
    // The corners reach well past the border so that the box covers (nearly) all of the screen.
    CameraSpec c = default_camera(grid, width, height);
    return framing_camera(grid, c.position - c.focus, c.up, width, height, 1.7f, c.fov_y_deg);
}

namespace {

std::string source_json(char name, bool sparse) {
    // J: nearest reconstruction (the thesis's J-field source), E: trilinear (its E-field source).
    std::string tf = sparse ? R"({"colormap": "red-green", "opacity": {"points": [[0, 0], [0.3, 0], [1, 0.5]]}})"
                            : R"({"colormap": "red-green"})";
    if (name == 'J')
        return R"({"name": "J", "expression": "length", "interpolation": "nearest", "transfer_function": )" + tf + "}";
    return R"({"name": "E", "expression": "length", "interpolation": "trilinear", "transfer_function": )" + tf + "}";
}

}  // namespace

Scene wake_scene(const std::string& sources, Grid grid, int width, int height, bool sparse) {
    std::string text = R"({"sources": [)";
    bool first = true;
    for (char c : sources)
        if (c != '+') {
            if (!first) text += ",";
            text += source_json(c, sparse);
            first = false;
        }
    text += "]}";
    Scene scene = parse_scene(text);
    if (sources == "E+E") scene.sources[1].interpolation = Interpolation::trilinear;
    scene.width = width;
    scene.height = height;
    scene.weight_a = 0.5f;
    scene.camera = filling_camera(grid, width, height);
    scene.camera_set = true;
    return scene;
}

double count_samples(const Scene& scene, Grid grid, const Brick* brick) {
    RenderParams p;
    p.camera = make_camera_frame(scene.camera, scene.width, scene.height);
    p.grid = grid;
    p.clip_cells = {scene.clip.min * to_vec3(grid.cells), scene.clip.max * to_vec3(grid.cells)};
    if (brick) {
        Vec3 lo = to_vec3(brick->lo), hi = to_vec3(brick->hi);
        p.clip_cells.lo = {std::max(p.clip_cells.lo.x, lo.x), std::max(p.clip_cells.lo.y, lo.y), std::max(p.clip_cells.lo.z, lo.z)};
        p.clip_cells.hi = {std::min(p.clip_cells.hi.x, hi.x), std::min(p.clip_cells.hi.y, hi.y), std::min(p.clip_cells.hi.z, hi.z)};
    }
    double dt = scene.step * min_component(grid.spacing), total = 0;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            Ray ray = camera_ray(p.camera, x, y);
            Vec3 e_origin = (ray.origin - grid.origin) / grid.spacing;
            Vec3 e_direction = ray.direction / grid.spacing;
            Vec3 inverse{1 / e_direction.x, 1 / e_direction.y, 1 / e_direction.z};
            Interval i = clipped_interval(p, e_origin, inverse, ray);
            if (i.t_far > i.t_near) total += (i.t_far - i.t_near) / dt;
        }
    return total;
}

}  // namespace iris
