// Helpers shared by the renderer tests: volumes on the test backend, scenes, image comparisons.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "composite/serial.h"
#include "core/scene.h"
#include "exec/device.h"
#include "image_compare.h"
#include "render/renderer.h"

namespace iris::test {

Backend backend();  // the backend this run tests (IRIS_TEST_BACKEND)

// A renderer over one whole scalar volume, its data copied to the backend.
struct Volume {
    Grid grid;
    std::vector<Buffer<float>> memory;
    std::unique_ptr<Renderer> renderer;

    Volume(Backend b, Grid g) : grid(g), renderer(std::make_unique<Renderer>(b)) {
        renderer->set_domain(grid, Brick{{0, 0, 0}, grid.cells});
    }
    void add(const std::string& name, const std::vector<float>& values, int components = 1) {
        memory.emplace_back(renderer->backend(), values.size());
        memory.back().upload(values.data(), values.size());
        FieldView view = scalar_view(memory.back().data(), {0, 0, 0}, grid.cells);
        if (components == 3) {
            view.components = 3;
            view.component_stride = 1;
            view.stride_x = 3;
            view.stride_y = 3LL * grid.cells.x;
            view.stride_z = 3LL * grid.cells.x * grid.cells.y;
        }
        renderer->set_field(name, view);
    }
};

inline std::vector<float> fill(Int3 n, const auto& f) {
    std::vector<float> v(size_t(n.x) * n.y * n.z);
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) v[i + size_t(n.x) * (j + size_t(n.y) * k)] = float(f(i, j, k));
    return v;
}

// A scene of one source with a transfer function document (JSON text).
inline Scene scene_with(const std::string& source_json, int width, int height) {
    Scene s = parse_scene("{\"sources\": [" + source_json + "]}");
    s.width = width;
    s.height = height;
    return s;
}

// An orthographic camera looking down -z at the grid's centre, image covering the grid's x-y face
// exactly (pixel centres on cell centres when the image is nx by ny).
inline CameraSpec looking_down_z(Grid g) {
    Box box = grid_box(g);
    CameraSpec c;
    Vec3 centre = (box.lo + box.hi) * 0.5f;
    c.position = {centre.x, centre.y, box.hi.z + 10};
    c.focus = centre;
    c.up = {0, 1, 0};
    c.orthographic = true;
    c.ortho_height = box.hi.y - box.lo.y;
    return c;
}

}  // namespace iris::test
