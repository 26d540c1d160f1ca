// Particle pushers in internal units (c = 1): advance u = γβ by one step dt under E and B at
// the particle. `qm_dt2` is (q/m)·dt/2. Boris is the default; Vay and Higuera–Cary keep E×B drifts
// exact for relativistic particles (Vay) and preserve phase-space volume as well (Higuera–Cary).
#pragma once

#include <cmath>

#include "core/platform.h"
#include "core/vec.h"

namespace iris::sim {

enum class Pusher { boris = 0, vay = 1, higuera_cary = 2 };

IRIS_CPU_GPU IRIS_INLINE Vec3 push_boris(Vec3 u, Vec3 e, Vec3 b, float qm_dt2) {
    Vec3 um = u + e * qm_dt2;
    float gamma = sqrtf(1.0f + dot(um, um));
    Vec3 t = b * (qm_dt2 / gamma);
    Vec3 s = t * (2.0f / (1.0f + dot(t, t)));
    Vec3 up = um + cross(um, t);
    Vec3 uplus = um + cross(up, s);
    return uplus + e * qm_dt2;
}

// Solves γ_new from u' and τ (shared by Vay and Higuera–Cary).
IRIS_CPU_GPU IRIS_INLINE float rotation_gamma(Vec3 u, Vec3 tau) {
    float ustar = dot(u, tau);
    float tau2 = dot(tau, tau);
    float sigma = 1.0f + dot(u, u) - tau2;
    return sqrtf(0.5f * (sigma + sqrtf(sigma * sigma + 4.0f * (tau2 + ustar * ustar))));
}

IRIS_CPU_GPU IRIS_INLINE Vec3 push_vay(Vec3 u, Vec3 e, Vec3 b, float qm_dt2) {
    float gamma = sqrtf(1.0f + dot(u, u));
    Vec3 v = u * (1.0f / gamma);
    Vec3 half = u + (e * 2.0f + cross(v, b)) * qm_dt2;  // u' = u + (q dt/m)(E + v×B/2)
    Vec3 tau = b * qm_dt2;
    Vec3 t = tau * (1.0f / rotation_gamma(half, tau));
    float s = 1.0f / (1.0f + dot(t, t));
    return (half + t * dot(half, t) + cross(half, t)) * s;
}

IRIS_CPU_GPU IRIS_INLINE Vec3 push_higuera_cary(Vec3 u, Vec3 e, Vec3 b, float qm_dt2) {
    Vec3 um = u + e * qm_dt2;
    Vec3 tau = b * qm_dt2;
    Vec3 t = tau * (1.0f / rotation_gamma(um, tau));
    float s = 1.0f / (1.0f + dot(t, t));
    Vec3 uplus = (um + t * dot(um, t) + cross(um, t)) * s;
    return uplus + e * qm_dt2 + cross(uplus, t);
}

IRIS_CPU_GPU IRIS_INLINE Vec3 push(Pusher kind, Vec3 u, Vec3 e, Vec3 b, float qm_dt2) {
    if (kind == Pusher::vay) return push_vay(u, e, b, qm_dt2);
    if (kind == Pusher::higuera_cary) return push_higuera_cary(u, e, b, qm_dt2);
    return push_boris(u, e, b, qm_dt2);
}

}  // namespace iris::sim
