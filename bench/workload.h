// The thesis's chapter 7 workload, shared by the render and strong-scaling benchmarks: the
// laser-wakefield-like volume, J (nearest) and E (trilinear) sources in Red-Green with the default
// opacity, alpha mode, seen from an oblique bird's-eye view that fills the screen.
#pragma once

#include <string>

#include "core/camera.h"
#include "core/scene.h"
#include "render/field.h"

namespace iris {

// The view that fills the screen with the volume (the worst case: almost every ray crosses it).
CameraSpec filling_camera(Grid grid, int width, int height);

// A scene of the sources named in `sources` ("J", "E", "J+E", "E+E": the second E trilinear too),
// weight 0.5 between two, the filling camera; `sparse`: opacity zero below 0.3 of the range.
Scene wake_scene(const std::string& sources, Grid grid, int width, int height, bool sparse = false);

// Lattice samples per frame of one source (rays x clipped length / step), counted on the host with
// the renderer's own geometry; within `brick` only, when given (the bricks' counts add up).
double count_samples(const Scene& scene, Grid grid, const Brick* brick = nullptr);

}  // namespace iris
