// The ray caster: one ray per pixel, written once for CPU and GPU. A brick renders only its share
// of each ray (the segments between lattice samples whose midpoint lies in the brick's half-open
// box), so that k bricks blended in visibility order give exactly the whole render.
//
// Each ray is cut into segments by the sample lattice t = m*dt (measured from the camera) and by
// the clipped volume's entry and exit T0, T1:  [T0, t_a], [t_a, t_a+dt], ..., [t_b, T1]. Full
// segments use the pre-integrated table; the two partial ones are integrated over their true length
// (docs/RENDERING.md, "The contract"), so the image converges without a bias of one step and moves
// continuously with the data.
#pragma once

#include <cstdint>

#include "core/camera.h"
#include "core/scene.h"
#include "render/field.h"
#include "render/sampler.h"

namespace iris {

constexpr float kOpacityCap = 1.0f - 1e-6f;  // A < 1, so extinction stays finite (docs/RENDERING.md)
// Sub-slabs of a partial segment: at least 8, more where its value sweeps more of the table.
constexpr int kPartialSubsteps = 8;
constexpr int kMaxPartialSubsteps = 64;

// Per-source state a kernel needs, all in the backend's memory.
struct SourceParams {
    float weight = 1;                       // w for A, 1-w for B
    float range_min = 0, range_scale = 1;   // v = clamp((value - min) * scale, 0, 1)
    const Vec4* transfer = nullptr;         // kTransferTableSize entries: RGB, A per reference length
    const Vec4* table = nullptr;            // table_size^2 pre-integrated entries: (premultiplied RGB, tau)
    uint64_t table_texture = 0;             // the same table as a linear-filtered 2D texture (GPU), or 0
    int table_size = 0;
    const float* block_min = nullptr;       // raw min / max of the source per block (empty-space skipping)
    const float* block_max = nullptr;
    int gradient_points = 0;                // 2D transfer function: opacity factor over |grad v| * L
    float gradient_x[kMaxGradientPoints] = {};
    float gradient_y[kMaxGradientPoints] = {};
};

struct RenderParams {
    CameraFrame camera;
    Grid grid;
    Brick brick;
    Box clip_cells;  // the clip box in cell-edge coordinates (global volume is [0, n])
    int plane_count = 0;
    Vec3 plane_point[kMaxClipPlanes], plane_normal[kMaxClipPlanes];
    float dt = 0.5f;                // sample spacing in world units
    float reference_length = 1;     // L = min(dx, dy, dz)
    Mode mode = Mode::alpha;
    float iso_value = 0.5f;
    float termination = 0;          // alpha: stop once transmittance falls below this
    int source_count = 1;
    SourceParams source[kMaxSources];
    // Empty-space skipping: blocks of block_size^3 cells from brick.lo; flags say "contributes nothing".
    bool skipping = false;
    int block_size = 8;
    Int3 block_count{0, 0, 0};
    const uint8_t* block_empty = nullptr;
    // Outputs, width*height each: premultiplied RGBA, depth (iso hit or mip maximum), per-source max v.
    Vec4* rgba = nullptr;
    float* depth = nullptr;
    float* maximum = nullptr;  // 2 per pixel, -1 where the ray met no sample
};

// The opacity of an optical depth, 1 - exp(-tau), without the cancellation of a faint medium.
IRIS_CPU_GPU inline float opacity_of(float tau) { return -expm1f(-tau); }

// x / (1 - exp(-x)), finite at 0: turns opacities back into optical depths without dividing by zero.
IRIS_CPU_GPU inline float depth_over_opacity(float tau) {
    if (tau < 1e-4f) return 1.0f + 0.5f * tau;
    return tau / opacity_of(tau);
}

IRIS_CPU_GPU IRIS_INLINE Vec4 lookup_transfer(const Vec4* table, float v) {
    float x = clampf(v, 0.0f, 1.0f) * float(kTransferTableSize - 1);
    int i = mini(int(x), kTransferTableSize - 2);
    return lerp(table[i], table[i + 1], x - float(i));
}

IRIS_CPU_GPU IRIS_INLINE Vec4 lookup_table(const SourceParams& s, float front, float back) {
    float scale = float(s.table_size - 1);
#if IRIS_DEVICE_PASS
    if (s.table_texture) {
        float4 t = tex2D<float4>(cudaTextureObject_t(s.table_texture), front * scale + 0.5f, back * scale + 0.5f);
        return {t.x, t.y, t.z, t.w};
    }
#endif
    float x = front * scale, y = back * scale;
    int i = mini(int(x), s.table_size - 2), j = mini(int(y), s.table_size - 2);
    float fx = x - i, fy = y - j;
    const Vec4* row0 = s.table + (long long)j * s.table_size;
    const Vec4* row1 = row0 + s.table_size;
    return lerp(lerp(row0[i], row0[i + 1], fx), lerp(row1[i], row1[i + 1], fx), fy);
}

IRIS_CPU_GPU inline float gradient_factor(const SourceParams& s, float g) {
    if (g <= s.gradient_x[0]) return s.gradient_y[0];
    for (int i = 1; i < s.gradient_points; ++i)
        if (g <= s.gradient_x[i]) {
            float t = (g - s.gradient_x[i - 1]) / fmaxf(s.gradient_x[i] - s.gradient_x[i - 1], 1e-30f);
            return s.gradient_y[i - 1] + t * (s.gradient_y[i] - s.gradient_y[i - 1]);
        }
    return s.gradient_y[s.gradient_points - 1];
}

// One ray's view of the sources: sampling, normalisation, gradients.
template <typename Sampler, int Sources>
struct RaySources {
    const RenderParams& p;
    Sampler samplers[Sources];  // by value: a pointer would force them into local memory
    Vec3 u_origin, u_direction;  // cell-centre coordinates along the ray: u(t) = u_origin + t*u_direction
    Vec3 max_u;

    IRIS_CPU_GPU IRIS_INLINE float value_at(int s, Vec3 u) const {
        u = {clampf(u.x, 0.0f, max_u.x), clampf(u.y, 0.0f, max_u.y), clampf(u.z, 0.0f, max_u.z)};
        const SourceParams& sp = p.source[s];
        return clampf((samplers[s](u) - sp.range_min) * sp.range_scale, 0.0f, 1.0f);
    }
    IRIS_CPU_GPU IRIS_INLINE Vec3 point(float t) const { return u_origin + u_direction * t; }
    IRIS_CPU_GPU IRIS_INLINE float value(int s, float t) const { return value_at(s, point(t)); }
    // Gradient of the normalised value in world units, by central differences half a cell apart.
    IRIS_CPU_GPU IRIS_INLINE Vec3 gradient(int s, Vec3 u) const {
        const float h = 0.5f;
        Vec3 g;
        for (int a = 0; a < 3; ++a) {
            Vec3 e{0, 0, 0};
            e[a] = h;
            g[a] = (value_at(s, u + e) - value_at(s, u - e)) / (2 * h * p.grid.spacing[a]);
        }
        return g;
    }
};

// The source whose maximum gives a mip pixel its depth: A, unless A has no weight.
IRIS_CPU_GPU inline int mip_depth_source(const RenderParams& p) {
    return (p.source_count > 1 && p.source[0].weight <= 0) ? 1 : 0;
}

// Segment boundaries of a ray: index k in [first-1, last+1]; k = first-1 is T0, k = last+1 is T1.
struct Lattice {
    float t0, t1, dt;
    int first, last;
    IRIS_CPU_GPU float boundary(int k) const {
        if (k <= first - 1) return t0;
        if (k >= last + 1) return t1;
        return float(k) * dt;
    }
};

// The ray's interval inside the clipped global volume, t >= 0 (nothing behind the camera).
IRIS_CPU_GPU inline Interval clipped_interval(const RenderParams& p, Vec3 e_origin, Vec3 e_inverse, Ray ray) {
    Box volume{{0, 0, 0}, to_vec3(p.grid.cells)};
    Interval a = intersect(volume, e_origin, e_inverse);
    Interval b = intersect(p.clip_cells, e_origin, e_inverse);
    float t_near = fmaxf(0.0f, fmaxf(a.t_near, b.t_near));
    float t_far = fminf(a.t_far, b.t_far);
    for (int i = 0; i < p.plane_count; ++i) {
        float along = dot(ray.direction, p.plane_normal[i]);
        float offset = dot(p.plane_point[i] - ray.origin, p.plane_normal[i]);  // kept where t*along >= offset
        if (along > 0) t_near = fmaxf(t_near, offset / along);
        else if (along < 0) t_far = fminf(t_far, offset / along);
        else if (offset > 0) t_far = -1;  // parallel and outside
    }
    return {t_near, t_far};
}

// Threads needed for an image: whole 8x8 tiles.
IRIS_CPU_GPU inline long long raycast_threads(int width, int height) {
    return (long long)((width + 7) / 8) * ((height + 7) / 8) * 64;
}

// `Sources` (1 or 2) is a template argument so that the per-source loops unroll and their small
// arrays stay in registers on the GPU. `AlphaOnly` compiles the alpha mode alone: without the iso
// search and shading and the mip bookkeeping the loop needs fewer registers, so more warps fit an SM.
template <typename Sampler, int Sources, bool AlphaOnly>
IRIS_CPU_GPU inline void render_pixel(const RenderParams& p, const Sampler (&samplers)[Sources], long long thread) {
    // Threads walk the image in 8x8 tiles: a warp covers 8x4 neighbouring rays, which share texture
    // cache lines far more than a run of 32 pixels along a row.
    int tiles_x = (p.camera.width + 7) / 8;
    long long tile = thread / 64;
    int within = int(thread % 64);
    int px = int(tile % tiles_x) * 8 + within % 8, py = int(tile / tiles_x) * 8 + within / 8;
    if (px >= p.camera.width || py >= p.camera.height) return;
    long long pixel = (long long)py * p.camera.width + px;
    Vec4 out{0, 0, 0, 0};
    float out_depth = INFINITY;
    float best[2] = {-1.0f, -1.0f};
    auto finish = [&]() {
        p.rgba[pixel] = out;
        p.depth[pixel] = out_depth;
        if (p.maximum) {
            p.maximum[2 * pixel] = best[0];
            p.maximum[2 * pixel + 1] = best[1];
        }
    };

    Ray ray = camera_ray(p.camera, px, py);
    // Cell-edge coordinates e = (x - origin) / spacing: the volume is [0, n], brick [lo, hi).
    Vec3 e_origin = (ray.origin - p.grid.origin) / p.grid.spacing;
    Vec3 e_direction = ray.direction / p.grid.spacing;
    Vec3 e_inverse{1.0f / e_direction.x, 1.0f / e_direction.y, 1.0f / e_direction.z};
    Interval whole = clipped_interval(p, e_origin, e_inverse, ray);
    if (!(whole.t_near < whole.t_far)) return finish();
    Box brick{to_vec3(p.brick.lo), to_vec3(p.brick.hi)};
    Interval mine = intersect(brick, e_origin, e_inverse);
    float c0 = fmaxf(mine.t_near, whole.t_near), c1 = fminf(mine.t_far, whole.t_far);
    if (!(c0 <= c1)) return finish();

    const float dt = p.dt;
    Lattice lattice{whole.t_near, whole.t_far, dt, int(floorf(whole.t_near / dt)) + 1,
                    int(ceilf(whole.t_far / dt)) - 1};
    // The segments whose midpoint can lie in [c0, c1], with one segment of margin each side.
    int k_begin = maxi(lattice.first - 1, int(floorf(c0 / dt)) - 1);
    int k_end = mini(lattice.last, int(ceilf(c1 / dt)) + 1);

    RaySources<Sampler, Sources> rs{p, {}, e_origin - Vec3{0.5f, 0.5f, 0.5f}, e_direction,
                                    to_vec3(p.grid.cells) - Vec3{1, 1, 1}};
    IRIS_UNROLL for (int s = 0; s < Sources; ++s) rs.samplers[s] = samplers[s];
    // The brick's half-open box, closed where it meets the volume's upper faces.
    auto owns = [&](Vec3 e) {
        for (int a = 0; a < 3; ++a) {
            bool upper_closed = p.brick.hi[a] == p.grid.cells[a];
            if (e[a] < float(p.brick.lo[a])) return false;
            if (upper_closed ? e[a] > float(p.brick.hi[a]) : e[a] >= float(p.brick.hi[a])) return false;
        }
        return true;
    };
    long long full_block = -1;
    // The block holding point e when it is flagged empty (or, for mip, cannot raise a maximum): the
    // t at which the ray leaves it; otherwise -1.
    auto empty_block_exit = [&](Vec3 e) -> float {
        Vec3 local = (e - to_vec3(p.brick.lo)) * (1.0f / p.block_size);
        Int3 b{int(floorf(local.x)), int(floorf(local.y)), int(floorf(local.z))};
        for (int a = 0; a < 3; ++a)
            if (local[a] < 0 || b[a] >= p.block_count[a]) return -1.0f;
        long long index = b.x + (long long)p.block_count.x * (b.y + (long long)p.block_count.y * b.z);
        if (index == full_block) return -1.0f;  // still in the block last found not empty
        if (!AlphaOnly && p.mode == Mode::mip) {
            IRIS_UNROLL for (int s = 0; s < Sources; ++s) {
                if (p.source[s].weight <= 0) continue;
                float top = clampf((p.source[s].block_max[index] - p.source[s].range_min) * p.source[s].range_scale,
                                   0.0f, 1.0f);
                if (top > best[s]) return -1.0f;
            }
        } else if (!p.block_empty[index]) {
            full_block = index;
            return -1.0f;
        }
        Vec3 lo = to_vec3(p.brick.lo) + to_vec3(b) * float(p.block_size);
        Vec3 hi = lo + Vec3{1, 1, 1} * float(p.block_size);
        hi = {fminf(hi.x, float(p.brick.hi.x)), fminf(hi.y, float(p.brick.hi.y)), fminf(hi.z, float(p.brick.hi.z))};
        return intersect(Box{lo, hi}, e_origin, e_inverse).t_far;
    };

    // The owned segments are consecutive (the brick is convex): trim the candidates at both ends once,
    // instead of testing every segment.
    auto owned = [&](int k) {
        float a = lattice.boundary(k), b = lattice.boundary(k + 1);
        return b > a && owns(e_origin + e_direction * (0.5f * (a + b)));
    };
    while (k_begin <= k_end && !owned(k_begin)) ++k_begin;
    while (k_end >= k_begin && !owned(k_end)) --k_end;

    float transmittance = 1.0f;
    Vec3 color{0, 0, 0};
    const int depth_source = mip_depth_source(p);
    float v_front[2] = {0, 0}, v_back[2] = {0, 0};
    int sampled_k = -2;  // the k whose back value v_back holds, for reuse as the next front
    const int n = Sources;

    for (int k = k_begin; k <= k_end; ++k) {
        float a = lattice.boundary(k), b = lattice.boundary(k + 1);
        if (!(b > a)) continue;
        if (p.skipping) {
            float exit = empty_block_exit(e_origin + e_direction * a);
            if (exit >= 0) {
                if (exit >= lattice.t1) break;  // the rest of the ray lies in this block
                int j = int(floorf(exit / dt));
                if (j > k && j <= lattice.last) {
                    k = j - 1;  // segments k..j-1 lie wholly inside the block: they add nothing
                    continue;
                }
            }
        }
        IRIS_UNROLL for (int s = 0; s < n; ++s) {
            v_front[s] = (sampled_k == k - 1) ? v_back[s] : rs.value(s, a);
            v_back[s] = rs.value(s, b);
        }
        sampled_k = k;
        bool full = k >= lattice.first && k + 1 <= lattice.last;
        float seg_length = b - a;

        if (!AlphaOnly && p.mode == Mode::mip) {
            IRIS_UNROLL for (int s = 0; s < n; ++s) {
                float m = fmaxf(v_front[s], v_back[s]);
                if (m > best[s]) {
                    best[s] = m;
                    if (s == depth_source) out_depth = v_front[s] >= v_back[s] ? a : b;
                }
            }
            continue;
        }

        if (!AlphaOnly && p.mode == Mode::iso) {
            float hit = INFINITY;
            int hit_source = -1;
            IRIS_UNROLL for (int s = 0; s < n; ++s) {
                if (p.source[s].weight <= 0) continue;
                float f0 = v_front[s] - p.iso_value, f1 = v_back[s] - p.iso_value;
                if (!((f0 < 0 && f1 >= 0) || (f0 >= 0 && f1 < 0))) continue;
                // Bisection on the reconstructed field, far below a cell (length / 2^14).
                float lo = a, hi = b;
                bool rising = f0 < 0;
                for (int it = 0; it < 14; ++it) {
                    float m = 0.5f * (lo + hi);
                    float fm = rs.value(s, m) - p.iso_value;
                    if ((fm >= 0) == rising) hi = m;
                    else lo = m;
                }
                float t = 0.5f * (lo + hi);
                if (t < hit) {
                    hit = t;
                    hit_source = s;
                }
            }
            if (hit_source < 0) continue;
            // Constant source indices only: a runtime index into the samplers would put them in local memory.
            Vec3 hit_point = rs.point(hit);
            Vec3 g = (Sources > 1 && hit_source == 1) ? rs.gradient(Sources - 1, hit_point) : rs.gradient(0, hit_point);
            float g_length = length(g);
            // Where the gradient vanishes the surface faces the viewer: no black spots.
            Vec3 normal = g_length > 1e-12f ? g * (1.0f / g_length) : -ray.direction;
            float facing = fabsf(dot(normal, ray.direction));  // head light: light and half vector = view
            Vec4 c = lookup_transfer(p.source[hit_source].transfer, p.iso_value);
            const float ambient = 0.15f, diffuse = 0.75f, specular = 0.3f;
            float highlight = specular * powf(facing, 32.0f);
            float shade = ambient + diffuse * facing;
            out = {fminf(c.x * shade + highlight, 1.0f), fminf(c.y * shade + highlight, 1.0f),
                   fminf(c.z * shade + highlight, 1.0f), 1.0f};
            out_depth = hit;
            return finish();
        }

        // Alpha: emission-absorption of the sources mixed as one medium (docs/RENDERING.md,
        // "The contract").
        float factor[2] = {1, 1};
        IRIS_UNROLL for (int s = 0; s < n; ++s) {
            factor[s] = p.source[s].weight;
            if (p.source[s].gradient_points > 0 && factor[s] > 0) {
                float L = p.reference_length;
                float g0 = length(rs.gradient(s, rs.point(a))) * L, g1 = length(rs.gradient(s, rs.point(b))) * L;
                factor[s] *= 0.5f * (gradient_factor(p.source[s], g0) + gradient_factor(p.source[s], g1));
            }
        }
        float seg_alpha;
        Vec3 seg_color;
        if (full) {
            // Pre-integrated per source; a weight or gradient factor scales the optical depth, and the
            // emission follows as C * alpha' / alpha (exact for constant colour).
            float tau_sum = 0;
            Vec3 weighted{0, 0, 0};
            IRIS_UNROLL for (int s = 0; s < n; ++s) {
                if (factor[s] <= 0) continue;
                Vec4 e = lookup_table(p.source[s], v_front[s], v_back[s]);
                float tau = e.w * factor[s];
                // Optical depth times average colour: C / alpha' * tau' == C * tau / alpha (per source).
                Vec3 c{e.x, e.y, e.z};
                weighted = weighted + c * (factor[s] * depth_over_opacity(e.w));
                tau_sum += tau;
            }
            seg_alpha = opacity_of(tau_sum);
            seg_color = weighted * (seg_alpha / fmaxf(tau_sum, 1e-30f));
            if (tau_sum < 1e-6f) seg_color = weighted * (1.0f - 0.5f * tau_sum);
        } else {
            // A partial segment: homogeneous sub-slabs over its true length.
            float sweep = 0;
            IRIS_UNROLL for (int s = 0; s < n; ++s) sweep = fmaxf(sweep, fabsf(v_back[s] - v_front[s]));
            int substeps = mini(kPartialSubsteps + int(ceilf(sweep * (p.source[0].table_size - 1))), kMaxPartialSubsteps);
            float h = seg_length / p.reference_length / substeps;  // in reference lengths
            float sub_t = 1.0f;
            seg_color = {0, 0, 0};
            for (int q = 0; q < substeps; ++q) {
                float w = (q + 0.5f) / substeps;
                float tau = 0;
                Vec3 emission{0, 0, 0};
                IRIS_UNROLL for (int s = 0; s < n; ++s) {
                    if (factor[s] <= 0) continue;
                    Vec4 c = lookup_transfer(p.source[s].transfer, v_front[s] + (v_back[s] - v_front[s]) * w);
                    float kappa = -logf(1.0f - fminf(c.w, kOpacityCap)) * factor[s] * h;
                    tau += kappa;
                    emission = emission + Vec3{c.x, c.y, c.z} * kappa;
                }
                float alpha_q = opacity_of(tau);
                Vec3 cq = tau > 1e-6f ? emission * (alpha_q / tau) : emission * (1.0f - 0.5f * tau);
                seg_color = seg_color + cq * sub_t;
                sub_t *= 1.0f - alpha_q;
            }
            seg_alpha = 1.0f - sub_t;
        }
        color = color + seg_color * transmittance;
        transmittance *= 1.0f - seg_alpha;
        if (transmittance < p.termination) break;
    }

    if (p.mode == Mode::alpha) out = {color.x, color.y, color.z, 1.0f - transmittance};
    finish();
}

}  // namespace iris
