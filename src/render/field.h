// Data sources: a view onto a simulation's field arrays where they already are (pointer, extents,
// strides, guard cells, the brick's place in the global grid), and the small functor chain that
// derives a scalar from it (ISAAC's `length | mul(2)`), evaluated per cell on CPU or GPU.
#pragma once

#include <string>

#include "core/vec.h"

namespace iris {

// The global grid (docs/RENDERING.md, "The contract"): cells, spacing and origin. Cell (i,j,k) is
// centred at origin + ((i+1/2)dx, (j+1/2)dy, (k+1/2)dz).
struct Grid {
    Int3 cells{1, 1, 1};
    Vec3 spacing{1, 1, 1};
    Vec3 origin{0, 0, 0};
};

IRIS_CPU_GPU inline Box grid_box(Grid grid) {
    return {grid.origin, grid.origin + to_vec3(grid.cells) * grid.spacing};
}

// The cells [lo, hi) of the global grid that one rank owns and renders.
struct Brick {
    Int3 lo{0, 0, 0}, hi{1, 1, 1};
};

IRIS_CPU_GPU inline Box brick_box(Grid grid, Brick brick) {
    return {grid.origin + to_vec3(brick.lo) * grid.spacing, grid.origin + to_vec3(brick.hi) * grid.spacing};
}

// A view of one field in memory the caller owns: `data_lo` is the global index of the first stored
// cell (brick.lo minus the guard), `extent` the stored cells (brick plus guards). Element (i,j,k),
// component c, is data[(i-lo.x)*stride.x + (j-lo.y)*stride.y + (k-lo.z)*stride.z + c*component_stride].
// So one struct serves a scalar array, an array of 3-vectors (component_stride 1, stride.x 3) and
// three separate component arrays (component_stride = distance between them).
struct FieldView {
    const float* data = nullptr;
    Int3 data_lo{0, 0, 0};
    Int3 extent{0, 0, 0};
    long long stride_x = 1, stride_y = 0, stride_z = 0;
    int components = 1;  // 1 or 3
    long long component_stride = 0;
};

// A dense scalar field of `extent` cells starting at global cell `data_lo`, x fastest.
IRIS_CPU_GPU inline FieldView scalar_view(const float* data, Int3 data_lo, Int3 extent) {
    FieldView view;
    view.data = data;
    view.data_lo = data_lo;
    view.extent = extent;
    view.stride_x = 1;
    view.stride_y = extent.x;
    view.stride_z = (long long)extent.x * extent.y;
    return view;
}

// A scalar from the components of a cell, then scalar operations applied left to right.
enum class VectorOp : int { first, length, length_squared, component_x, component_y, component_z };
enum class ScalarOp : int { mul, add, abs, sqrt, square, pow, log10, negate };

constexpr int kMaxExpressionOps = 8;

struct Expression {
    VectorOp vector_op = VectorOp::first;
    int count = 0;
    ScalarOp ops[kMaxExpressionOps] = {};
    float arguments[kMaxExpressionOps] = {};
};

// Parses "length | mul(2) | add(-1)": an optional vector reduction (length, length2 / squared,
// x, y, z) first, then scalar operations mul(c), add(c), abs, sqrt, square, pow(c), log10, negate.
// "" is the identity of a scalar field and the length of a vector field. Throws iris::Error on bad
// syntax, naming `key`. A vector reduction on a scalar field is rejected by validate_expression.
Expression parse_expression(const std::string& text, const std::string& key);
void validate_expression(const Expression& expression, int components, const std::string& key);

IRIS_CPU_GPU inline float apply_expression(const Expression& e, const float* c, int components) {
    float s = c[0];
    if (components == 3) {
        switch (e.vector_op) {
            case VectorOp::first:
            case VectorOp::length: s = sqrtf(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]); break;
            case VectorOp::length_squared: s = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]; break;
            case VectorOp::component_x: s = c[0]; break;
            case VectorOp::component_y: s = c[1]; break;
            case VectorOp::component_z: s = c[2]; break;
        }
    }
    for (int i = 0; i < e.count; ++i) {
        float a = e.arguments[i];
        switch (e.ops[i]) {
            case ScalarOp::mul: s *= a; break;
            case ScalarOp::add: s += a; break;
            case ScalarOp::abs: s = fabsf(s); break;
            case ScalarOp::sqrt: s = sqrtf(fmaxf(s, 0.0f)); break;
            case ScalarOp::square: s = s * s; break;
            case ScalarOp::pow: s = powf(fabsf(s), a); break;
            case ScalarOp::log10: s = log10f(fmaxf(s, 1e-30f)); break;
            case ScalarOp::negate: s = -s; break;
        }
    }
    return s;
}

// The derived scalar at global cell (i, j, k), which must lie in the view's stored extent.
IRIS_CPU_GPU inline float field_value(const FieldView& f, const Expression& e, int i, int j, int k) {
    long long base = (long long)(i - f.data_lo.x) * f.stride_x + (long long)(j - f.data_lo.y) * f.stride_y +
                     (long long)(k - f.data_lo.z) * f.stride_z;
    float c[3];
    c[0] = f.data[base];
    if (f.components == 3) {
        c[1] = f.data[base + f.component_stride];
        c[2] = f.data[base + 2 * f.component_stride];
    }
    return apply_expression(e, c, f.components);
}

}  // namespace iris
