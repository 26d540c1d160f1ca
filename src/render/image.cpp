#include "render/image.h"

#include "core/error.h"

namespace iris {

void blend_behind(LocalImage& front, const LocalImage& back) {
    if (front.width != back.width || front.height != back.height || front.mode != back.mode)
        throw Error("blend_behind: images differ in size or mode");
    size_t n = front.rgba.size();
    for (size_t i = 0; i < n; ++i) {
        if (front.mode == Mode::iso) {
            if (back.depth[i] < front.depth[i]) {
                front.rgba[i] = back.rgba[i];
                front.depth[i] = back.depth[i];
            }
        } else if (front.mode == Mode::mip) {
            for (int s = 0; s < 2; ++s) {
                if (back.maximum[2 * i + s] > front.maximum[2 * i + s]) {
                    front.maximum[2 * i + s] = back.maximum[2 * i + s];
                    if (s == front.depth_source) front.depth[i] = back.depth[i];
                }
            }
        } else {
            float t = 1.0f - front.rgba[i].w;
            front.rgba[i] = front.rgba[i] + back.rgba[i] * t;
        }
    }
}

RgbImage finish_image(const LocalImage& image, const Scene& scene) {
    RgbImage out;
    out.width = scene.width;
    out.height = scene.height;
    out.pixels.resize(size_t(out.width) * out.height);
    float weights[2] = {scene.sources.size() > 1 ? scene.weight_a : 1.0f, 1.0f - scene.weight_a};
    Vec3 bg = scene.background;
    // Rows are independent; on rank 0 of an in situ run this is on every frame's critical path.
#pragma omp parallel for schedule(static)
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            // Nearest pixel of a smaller (preview) image.
            int sx = int((long long)x * image.width / out.width), sy = int((long long)y * image.height / out.height);
            size_t i = size_t(sy) * image.width + sx;
            Vec4 c = image.rgba[i];
            if (image.mode == Mode::mip) {
                c = {0, 0, 0, 0};
                for (size_t s = 0; s < scene.sources.size() && s < 2; ++s) {
                    float v = image.maximum[2 * i + s];
                    if (v < 0) continue;
                    Vec4 tf = sample_transfer_function(scene.sources[s].transfer_function, v);
                    float a = tf.w * weights[s];
                    c = c + Vec4{tf.x * a, tf.y * a, tf.z * a, a};
                }
                c.w = fminf(c.w, 1.0f);
            }
            float t = 1.0f - c.w;
            out.pixels[size_t(y) * out.width + x] = {c.x + bg.x * t, c.y + bg.y * t, c.z + bg.z * t};
        }
    return out;
}

}  // namespace iris
