// Small value types shared by host and device code: 3- and 4-vectors, integer triples, boxes.
// Plain structs with free functions, so they pass by value into kernels unchanged.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/platform.h"

namespace iris {

struct Vec3 {
    float x = 0, y = 0, z = 0;
    IRIS_CPU_GPU float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    IRIS_CPU_GPU float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

struct Vec4 {
    float x = 0, y = 0, z = 0, w = 0;
};

struct Int3 {
    int x = 0, y = 0, z = 0;
    IRIS_CPU_GPU int operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    IRIS_CPU_GPU int& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

IRIS_CPU_GPU inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
IRIS_CPU_GPU inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
IRIS_CPU_GPU inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
IRIS_CPU_GPU inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
IRIS_CPU_GPU inline Vec3 operator*(float s, Vec3 a) { return {a.x * s, a.y * s, a.z * s}; }
IRIS_CPU_GPU inline Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
IRIS_CPU_GPU inline Vec3 operator/(Vec3 a, Vec3 b) { return {a.x / b.x, a.y / b.y, a.z / b.z}; }
IRIS_CPU_GPU inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
IRIS_CPU_GPU inline Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
IRIS_CPU_GPU inline float length(Vec3 a) { return sqrtf(dot(a, a)); }
IRIS_CPU_GPU inline Vec3 normalize(Vec3 a) {
    float l = length(a);
    return l > 0 ? a * (1.0f / l) : a;
}
IRIS_CPU_GPU inline Vec3 to_vec3(Int3 a) { return {float(a.x), float(a.y), float(a.z)}; }
IRIS_CPU_GPU inline float min_component(Vec3 a) { return fminf(a.x, fminf(a.y, a.z)); }

IRIS_CPU_GPU inline Vec4 operator+(Vec4 a, Vec4 b) { return {a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w}; }
IRIS_CPU_GPU inline Vec4 operator*(Vec4 a, float s) { return {a.x * s, a.y * s, a.z * s, a.w * s}; }
IRIS_CPU_GPU inline Vec4 lerp(Vec4 a, Vec4 b, float t) { return a * (1 - t) + b * t; }

IRIS_CPU_GPU inline float clampf(float v, float lo, float hi) { return fminf(fmaxf(v, lo), hi); }
IRIS_CPU_GPU inline int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }
IRIS_CPU_GPU inline int mini(int a, int b) { return a < b ? a : b; }
IRIS_CPU_GPU inline int maxi(int a, int b) { return a > b ? a : b; }

// An axis-aligned box in world coordinates.
struct Box {
    Vec3 lo, hi;
};

// The parameter interval [t_near, t_far] of a ray inside a box (slab method); empty when t_near > t_far.
struct Interval {
    float t_near, t_far;
};

IRIS_CPU_GPU inline Interval intersect(Box box, Vec3 origin, Vec3 inv_direction) {
    float t_near = -INFINITY, t_far = INFINITY;
    for (int a = 0; a < 3; ++a) {
        float t1 = (box.lo[a] - origin[a]) * inv_direction[a];
        float t2 = (box.hi[a] - origin[a]) * inv_direction[a];
        // A ray parallel to a slab gives NaN (0 * inf) when it lies on the face: count it as inside.
        if (t1 != t1) t1 = -INFINITY;
        if (t2 != t2) t2 = INFINITY;
        t_near = fmaxf(t_near, fminf(t1, t2));
        t_far = fminf(t_far, fmaxf(t1, t2));
    }
    return {t_near, t_far};
}

}  // namespace iris
