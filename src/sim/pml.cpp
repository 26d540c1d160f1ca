#include "sim/pml.h"

#include <algorithm>
#include <cmath>

#include "sim/launch.h"

namespace iris::sim {

namespace {

// Where thread t of a slab's kernel works: the storage index of its owned cell and the cell's
// global coordinate along the slab's axis.
struct SlabCell {
    int64_t storage;
    int along;
};

struct SlabShape {
    int axis, low_begin, low, high_begin, high;  // low / high: cells of each range along the axis
    int span, across_b, across_c;                // span = low + high; owned extents of the other axes
    Int3 lo;                                     // the brick's first owned cell (global)
    Layout l;
    IRIS_CPU_GPU IRIS_INLINE SlabCell cell(int64_t t) const {
        const int q = int(t % span);
        const int64_t rest = t / span;
        const int u = int(rest % across_b), v = int(rest / across_b);
        const int along = q < low ? low_begin + q : high_begin + (q - low);
        int own[3];
        own[axis] = along;
        own[(axis + 1) % 3] = u;
        own[(axis + 2) % 3] = v;
        return {l.index(own[0] + l.guard, own[1] + l.guard, own[2] + l.guard), along + lo[axis]};
    }
};

SlabShape shape_of(const PmlSlab& s, const Layout& l) {
    const int b = (s.axis + 1) % 3, c = (s.axis + 2) % 3;
    return {s.axis, s.low_begin, s.low_end - s.low_begin, s.high_begin, s.high_end - s.high_begin,
            (s.low_end - s.low_begin) + (s.high_end - s.high_begin), l.cells[b], l.cells[c], l.lo, l};
}

// The recursion's coefficients for a step of `dt` where the grading gives σ.
IRIS_CPU_GPU IRIS_INLINE void coefficients(float sigma, float dt, float& b, float& c) {
    b = expf(-sigma * dt);
    c = b - 1.0f;
}

}  // namespace

Pml::Pml(Backend backend, const Layout& l, Int3 global_cells, Int3 layers, const bool open_low[3], const bool open_high[3],
         const float inv_d[3], float dt)
    : backend_(backend), layout_(l) {
    for (int a = 0; a < 3; ++a) {
        inv_d_[a] = inv_d[a];
        PmlGrading& g = grading_[a];
        g.layers = layers[a];
        g.cells = global_cells[a];
        g.low = open_low[a] && layers[a] > 0;
        g.high = open_high[a] && layers[a] > 0;
        g.sigma_max = 0.4f * (3 + 1) * inv_d[a];
        PmlSlab& s = slabs_[a];
        s.axis = a;
        // The owned cells [lo, lo + cells) of this rank that lie in the layers [0, n) and [N - n, N).
        const int first = l.lo[a], last = l.lo[a] + l.cells[a];
        if (g.low) {
            s.low_begin = 0;
            s.low_end = std::clamp(layers[a] - first, 0, l.cells[a]);
        }
        if (g.high) {
            s.high_begin = std::clamp(global_cells[a] - layers[a] - first, 0, l.cells[a]);
            s.high_end = l.cells[a];
            if (last <= global_cells[a] - layers[a]) s.high_begin = s.high_end;
        }
        const int64_t across = int64_t(l.cells[(a + 1) % 3]) * l.cells[(a + 2) % 3];
        s.count = int64_t((s.low_end - s.low_begin) + (s.high_end - s.high_begin)) * across;
        if (s.count > 0) {
            s.psi_e = Buffer<float>(backend, size_t(2 * s.count));
            s.psi_b = Buffer<float>(backend, size_t(2 * s.count));
            s.psi_e.zero();
            s.psi_b.zero();
        }
    }
}

bool Pml::active() const { return slabs_[0].count + slabs_[1].count + slabs_[2].count > 0; }

void Pml::correct_e(Fields& f, float dt) {
    VectorField e = f.view(f.e), bf = f.view(f.b);
    for (PmlSlab& s : slabs_) {
        if (s.count == 0) continue;
        const SlabShape shape = shape_of(s, layout_);
        const PmlGrading g = grading_[s.axis];
        const int a = s.axis, c1 = (a + 1) % 3, c2 = (a + 2) % 3;
        const int64_t stride = layout_.stride(a), count = s.count;
        const float inv = inv_d_[a];
        float* psi = s.psi_e.data();
        launch(backend_, "pml E", count, [=] IRIS_CPU_GPU(int64_t t) {
            const SlabCell cell = shape.cell(t);
            const int64_t n = cell.storage;
            float b, c;
            coefficients(g.sigma_at(float(cell.along)), dt, b, c);  // E_c1, E_c2 sit on the nodes along a
            // E_c1 holds −∂a B_c2 in its curl, E_c2 holds +∂a B_c1 (backward differences).
            const float d_b2 = (bf.c[c2][n] - bf.c[c2][n - stride]) * inv;
            const float d_b1 = (bf.c[c1][n] - bf.c[c1][n - stride]) * inv;
            const float p1 = b * psi[t] + c * d_b2, p2 = b * psi[count + t] + c * d_b1;
            psi[t] = p1;
            psi[count + t] = p2;
            e.c[c1][n] -= dt * p1;
            e.c[c2][n] += dt * p2;
        });
    }
}

void Pml::correct_b(Fields& f, float dt) {
    VectorField e = f.view(f.e), bf = f.view(f.b);
    for (PmlSlab& s : slabs_) {
        if (s.count == 0) continue;
        const SlabShape shape = shape_of(s, layout_);
        const PmlGrading g = grading_[s.axis];
        const int a = s.axis, c1 = (a + 1) % 3, c2 = (a + 2) % 3;
        const int64_t stride = layout_.stride(a), count = s.count;
        const float inv = inv_d_[a];
        float* psi = s.psi_b.data();
        launch(backend_, "pml B", count, [=] IRIS_CPU_GPU(int64_t t) {
            const SlabCell cell = shape.cell(t);
            const int64_t n = cell.storage;
            float b, c;
            coefficients(g.sigma_at(float(cell.along) + 0.5f), dt, b, c);  // B_c1, B_c2 sit half a cell up along a
            // −dt·curl E: B_c1 gains +∂a E_c2, B_c2 loses ∂a E_c1 (forward differences).
            const float d_e2 = (e.c[c2][n + stride] - e.c[c2][n]) * inv;
            const float d_e1 = (e.c[c1][n + stride] - e.c[c1][n]) * inv;
            const float p1 = b * psi[t] + c * d_e2, p2 = b * psi[count + t] + c * d_e1;
            psi[t] = p1;
            psi[count + t] = p2;
            bf.c[c1][n] += dt * p1;
            bf.c[c2][n] -= dt * p2;
        });
    }
}

void Pml::shift_y() {
    for (PmlSlab& s : slabs_) {
        if (s.count == 0) continue;
        const SlabShape shape = shape_of(s, layout_);
        const int64_t count = s.count;
        Buffer<float> moved(backend_, size_t(4 * count));
        float* out = moved.data();
        const float* psi_e = s.psi_e.data();
        const float* psi_b = s.psi_b.data();
        // The value one cell up along y, or zero where that lies outside this rank's part of the slab.
        launch(backend_, "pml shift", 4 * count, [=] IRIS_CPU_GPU(int64_t w) {
            const int64_t t = w % count;
            const float* src = w < 2 * count ? psi_e + (w / count) * count : psi_b + (w / count - 2) * count;
            const int q = int(t % shape.span);
            const int64_t rest = t / shape.span;
            const int u = int(rest % shape.across_b), v = int(rest / shape.across_b);
            int64_t up = -1;
            if (shape.axis == 1) {
                const bool last = q < shape.low ? q + 1 == shape.low : q + 1 == shape.span;
                if (!last) up = t + 1;
            } else if (shape.axis == 0) {  // y is the first of the other axes
                if (u + 1 < shape.across_b) up = t + shape.span;
            } else {  // axis z: y is the second
                if (v + 1 < shape.across_c) up = t + int64_t(shape.span) * shape.across_b;
            }
            out[w] = up >= 0 ? src[up] : 0.0f;
        });
        detail::copy(backend_, s.psi_e.data(), backend_, out, size_t(2 * count) * sizeof(float));
        detail::copy(backend_, s.psi_b.data(), backend_, out + 2 * count, size_t(2 * count) * sizeof(float));
    }
}

}  // namespace iris::sim
