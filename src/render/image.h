// Images a brick render produces and what a finished frame is made of.
#pragma once

#include <vector>

#include "core/scene.h"
#include "core/vec.h"
#include "exec/device.h"

namespace iris {

// A local (or composited) render on the host: premultiplied RGBA over nothing, the depth of the
// iso hit (or of source A's maximum in mip; +inf where none), and for mip each source's maximum
// normalised value (-1 where the ray met no sample). Ready for sort-last compositing.
struct LocalImage {
    int width = 0, height = 0;
    Mode mode = Mode::alpha;
    int depth_source = 0;  // mip: the source whose maximum the depth follows
    std::vector<Vec4> rgba;
    std::vector<float> depth;
    std::vector<float> maximum;  // 2 per pixel, mip only
};

// A local render left in the memory of the backend that made it (device memory for CUDA): the same
// channels as LocalImage, owned by the renderer and valid until its next render.
struct ResidentImage {
    Backend backend = Backend::cpu;
    int width = 0, height = 0;
    Mode mode = Mode::alpha;
    int depth_source = 0;
    Vec4* rgba = nullptr;
    float* depth = nullptr;
    float* maximum = nullptr;  // mip only
};

// A finished frame: linear RGB, row 0 at the top.
struct RgbImage {
    int width = 0, height = 0;
    std::vector<Vec3> pixels;
};

// Blends `back` behind `front` (both premultiplied, front-to-back "over"), depth-compositing for iso
// and maximum for mip. The order of the sort-last compositor.
void blend_behind(LocalImage& front, const LocalImage& back);

// The frame the user sees: for mip the maxima coloured by the transfer functions and weights
// (docs/RENDERING.md, "The contract"), then everything over the scene's background. A preview
// rendered at a lower resolution is enlarged to the scene's image size by nearest pixels.
RgbImage finish_image(const LocalImage& image, const Scene& scene);

}  // namespace iris
