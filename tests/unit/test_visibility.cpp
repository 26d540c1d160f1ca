// Visibility order against brute force: along every sampled ray, the bricks it crosses must come in
// the order's sequence. Elongated bricks, cameras inside the volume, orthographic views.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "composite/decomposition.h"
#include "core/camera.h"

using namespace iris;

namespace {

TEST(Visibility, OrderAgreesWithEveryRay) {
    std::mt19937 random(17);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    int cameras = 0;
    for (int trial = 0; trial < 300; ++trial) {
        Decomposition d{{1 + int(random() % 5), 1 + int(random() % 4), 1 + int(random() % 3)}};
        // Elongated cells and bricks: the case where sorting brick centres by distance fails.
        Grid grid{{20 + int(random() % 40), 8 + int(random() % 60), 6 + int(random() % 30)},
                  {0.5f + 2 * unit(random), 0.5f + 2 * unit(random), 0.5f + 2 * unit(random)},
                  {unit(random) * 10 - 5, unit(random) * 10 - 5, unit(random) * 10 - 5}};
        Box box = grid_box(grid);
        Vec3 size = box.hi - box.lo;
        CameraSpec spec;
        bool inside = trial % 3 == 0;
        Vec3 a{unit(random), unit(random), unit(random)};
        spec.position = inside ? box.lo + a * size : box.lo + (a * 3.0f - Vec3{1, 1, 1}) * size;
        spec.focus = box.lo + Vec3{unit(random), unit(random), unit(random)} * size;
        if (length(spec.focus - spec.position) < 1e-3f) continue;
        spec.up = normalize(Vec3{unit(random) - 0.5f, unit(random) - 0.5f, unit(random) - 0.5f});
        if (length(cross(spec.up, spec.focus - spec.position)) < 1e-3f) continue;
        spec.fov_y_deg = 20 + 100 * unit(random);
        spec.orthographic = trial % 5 == 1;
        spec.ortho_height = length(size);
        CameraFrame frame = make_camera_frame(spec, 24, 18);
        std::vector<int> order = visibility_order(grid, d, frame);
        ASSERT_EQ(int(order.size()), d.count());
        std::vector<int> position(d.count());
        for (int i = 0; i < d.count(); ++i) position[order[i]] = i;
        ++cameras;
        for (int py = 0; py < frame.height; ++py)
            for (int px = 0; px < frame.width; ++px) {
                Ray ray = camera_ray(frame, px, py);
                Vec3 inverse{1 / ray.direction.x, 1 / ray.direction.y, 1 / ray.direction.z};
                std::vector<std::pair<float, int>> crossed;  // (entry t, rank)
                for (int r = 0; r < d.count(); ++r) {
                    Interval i = intersect(brick_box(grid, brick_of(grid, d, r)), ray.origin, inverse);
                    float t0 = std::max(i.t_near, 0.0f);
                    if (t0 < i.t_far - 1e-4f) crossed.emplace_back(t0, r);
                }
                std::sort(crossed.begin(), crossed.end());
                for (size_t i = 1; i < crossed.size(); ++i) {
                    // Bricks entered at the same t (the ray runs along a shared face) may come in either order.
                    if (crossed[i].first - crossed[i - 1].first < 1e-4f) continue;
                    ASSERT_LT(position[crossed[i - 1].second], position[crossed[i].second])
                        << "trial " << trial << " pixel " << px << "," << py;
                }
            }
    }
    EXPECT_GT(cameras, 250);
}

}  // namespace
