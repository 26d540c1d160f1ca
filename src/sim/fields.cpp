#include "sim/fields.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/launch.h"
#include "sim/reduce.h"

namespace iris::sim {

namespace {
int copies_for(Backend backend) { return backend == Backend::cpu ? std::max(1, omp_get_max_threads()) : 1; }
}  // namespace

Fields::Fields(Backend backend, const Layout& l)
    : layout(l), e(backend, size_t(3 * l.volume())), b(backend, size_t(3 * l.volume())),
      j(backend, size_t(3 * l.volume() * copies_for(backend))), current_copies(copies_for(backend)) {
    e.zero();
    b.zero();
    j.zero();
}

void sum_current_copies(Fields& f) {
    if (f.current_copies <= 1) return;
    float* j = f.j.data();
    const int64_t n = 3 * f.layout.volume();
    const int copies = f.current_copies;
    launch(f.backend(), "sum current copies", n, [=] IRIS_CPU_GPU(int64_t t) {
        float s = j[t];
        for (int c = 1; c < copies; ++c) s += j[t + c * n];
        j[t] = s;
    });
}

void advance_b(Fields& f, SolverStep s, float dt) {
    Layout l = f.layout;
    VectorField e = f.view(f.e), b = f.view(f.b);
    const int64_t sx = 1, sy = l.stride(1), sz = l.stride(2);
    const float ix = s.inv_d[0] * dt, iy = s.inv_d[1] * dt, iz = s.inv_d[2] * dt;
    launch(f.backend(), "advance B", l.volume(), [=] IRIS_CPU_GPU(int64_t n) {
        int i = int(n % l.extent.x), j = int((n / l.extent.x) % l.extent.y), k = int(n / (int64_t(l.extent.x) * l.extent.y));
        if (i + 1 >= l.extent.x || j + 1 >= l.extent.y || k + 1 >= l.extent.z) return;
        // Forward differences: B sits half a cell above E along the differentiated axes.
        b.c[0][n] -= (e.c[2][n + sy] - e.c[2][n]) * iy - (e.c[1][n + sz] - e.c[1][n]) * iz;
        b.c[1][n] -= (e.c[0][n + sz] - e.c[0][n]) * iz - (e.c[2][n + sx] - e.c[2][n]) * ix;
        b.c[2][n] -= (e.c[1][n + sx] - e.c[1][n]) * ix - (e.c[0][n + sy] - e.c[0][n]) * iy;
    });
}

void advance_e(Fields& f, SolverStep s) {
    Layout l = f.layout;
    VectorField e = f.view(f.e), b = f.view(f.b), J = f.view(f.j);
    const int64_t sx = 1, sy = l.stride(1), sz = l.stride(2);
    const float dt = s.dt, ix = s.inv_d[0] * dt, iy = s.inv_d[1] * dt, iz = s.inv_d[2] * dt;
    launch(f.backend(), "advance E", l.volume(), [=] IRIS_CPU_GPU(int64_t n) {
        int i = int(n % l.extent.x), j = int((n / l.extent.x) % l.extent.y), k = int(n / (int64_t(l.extent.x) * l.extent.y));
        if (i == 0 || j == 0 || k == 0) return;
        e.c[0][n] += (b.c[2][n] - b.c[2][n - sy]) * iy - (b.c[1][n] - b.c[1][n - sz]) * iz - dt * J.c[0][n];
        e.c[1][n] += (b.c[0][n] - b.c[0][n - sz]) * iz - (b.c[2][n] - b.c[2][n - sx]) * ix - dt * J.c[1][n];
        e.c[2][n] += (b.c[1][n] - b.c[1][n - sx]) * ix - (b.c[0][n] - b.c[0][n - sy]) * iy - dt * J.c[2][n];
    });
}

void apply_absorber(Fields& f, const Absorber& a) {
    bool any = false;
    for (int ax = 0; ax < 3; ++ax) any = any || (a.cells[ax] > 0 && (a.open_low[ax] || a.open_high[ax]));
    if (!any) return;
    Layout l = f.layout;
    VectorField e = f.view(f.e), b = f.view(f.b);
    launch(f.backend(), "field absorber", l.owned_volume(), [=] IRIS_CPU_GPU(int64_t n) {
        int64_t s = l.owned_index(n);
        int cell[3] = {int(n % l.cells.x), int((n / l.cells.x) % l.cells.y), int(n / (int64_t(l.cells.x) * l.cells.y))};
        float exponent = 0;
        for (int ax = 0; ax < 3; ++ax) {
            int g = cell[ax] + l.lo[ax];
            // Depth into the layer: `cells` at the outermost cell, 1 at the innermost damped one.
            int low = a.cells[ax] - g, high = g - (a.global_cells[ax] - 1 - a.cells[ax]);
            if (a.open_low[ax] && low > 0) exponent += a.strength[ax] * float(low) * float(low);
            if (a.open_high[ax] && high > 0) exponent += a.strength[ax] * float(high) * float(high);
        }
        if (exponent == 0) return;
        float factor = expf(-exponent);
        for (int c = 0; c < 3; ++c) {
            e.c[c][s] *= factor;
            b.c[c][s] *= factor;
        }
    });
}

void smooth_binomial(Backend backend, const Layout& l, float* data, int components, float* scratch) {
    const int64_t volume = l.volume();
    float* J = data;
    float* tmp = scratch;
    // Separable: one 1-2-1 pass per axis, data -> scratch -> data -> ...; guards stay as they were
    // (filled by the caller), the owned cells need only one guard layer per axis.
    for (int axis = 0; axis < 3; ++axis) {
        int64_t stride = l.stride(axis);
        const float* src = axis % 2 == 0 ? J : tmp;
        float* dst = axis % 2 == 0 ? tmp : J;
        launch(backend, "smooth", components * volume, [=] IRIS_CPU_GPU(int64_t t) {
            int64_t n = t % volume;
            int i = int(n % l.extent.x), j = int((n / l.extent.x) % l.extent.y), k = int(n / (int64_t(l.extent.x) * l.extent.y));
            int p = axis == 0 ? i : (axis == 1 ? j : k);
            int e = l.extent[axis];
            if (p == 0 || p + 1 >= e) {
                dst[t] = src[t];
                return;
            }
            dst[t] = 0.25f * src[t - stride] + 0.5f * src[t] + 0.25f * src[t + stride];
        });
    }
    // Three passes end in scratch: copy back.
    launch(backend, "smooth copy", components * volume, [=] IRIS_CPU_GPU(int64_t t) { J[t] = tmp[t]; });
}

void smooth_current(Fields& f, Buffer<float>& scratch) { smooth_binomial(f.backend(), f.layout, f.j.data(), 3, scratch.data()); }

void field_energy(Fields& f, double out[2]) {
    Layout l = f.layout;
    VectorField e = f.view(f.e), b = f.view(f.b);
    Buffer<double> scratch;
    out[0] = reduce_sum(f.backend(), l.owned_volume(), [=] IRIS_CPU_GPU(int64_t n) {
        int64_t s = l.owned_index(n);
        return 0.5 * (double(e.c[0][s]) * e.c[0][s] + double(e.c[1][s]) * e.c[1][s] + double(e.c[2][s]) * e.c[2][s]);
    }, scratch);
    out[1] = reduce_sum(f.backend(), l.owned_volume(), [=] IRIS_CPU_GPU(int64_t n) {
        int64_t s = l.owned_index(n);
        return 0.5 * (double(b.c[0][s]) * b.c[0][s] + double(b.c[1][s]) * b.c[1][s] + double(b.c[2][s]) * b.c[2][s]);
    }, scratch);
}

}  // namespace iris::sim
