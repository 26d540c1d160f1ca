#include "render/empty_space.h"

#include "exec/parallel_for.h"

namespace iris {

BlockLayout block_layout(Brick brick, int block_size) {
    BlockLayout layout;
    layout.block_size = block_size;
    for (int a = 0; a < 3; ++a) layout.count[a] = (brick.hi[a] - brick.lo[a] + block_size - 1) / block_size;
    return layout;
}

namespace {

// The x cells any block's samples read: one layer past the brick, clamped to the stored cells and
// the volume (docs/RENDERING.md, "The contract": reconstruction). first > last when there are none.
struct ColumnSpan {
    int first = 0, last = -1;
    int count() const { return last >= first ? last - first + 1 : 0; }
};

IRIS_CPU_GPU inline ColumnSpan column_span(const FieldView& field, Grid grid, Brick brick) {
    ColumnSpan s;
    s.first = maxi(brick.lo.x - 1, maxi(field.data_lo.x, 0));
    s.last = mini(brick.hi.x, mini(field.data_lo.x + field.extent.x, grid.cells.x) - 1);
    return s;
}

}  // namespace

long long block_range_columns(const FieldView& field, Grid grid, Brick brick, BlockLayout layout) {
    return 4LL * column_span(field, grid, brick).count() * layout.count.y * layout.count.z;
}

void build_block_ranges(Backend backend, const FieldView& field, const Expression& expression, Grid grid,
                        Brick brick, BlockLayout layout, float* columns, float* touched_min, float* touched_max,
                        float* interior_min, float* interior_max) {
    const ColumnSpan span = column_span(field, grid, brick);
    const long long width = span.count(), rows = (long long)layout.count.y * layout.count.z;
    // Pass 1: one thread per (x cell, block row); x fastest, so a warp reads 32 neighbouring cells.
    float* c_touched_min = columns;
    float* c_touched_max = columns + width * rows;
    float* c_interior_min = columns + 2 * width * rows;
    float* c_interior_max = columns + 3 * width * rows;
    if (width > 0)
        parallel_for(backend, "block_range_columns", width * rows, [=] IRIS_CPU_GPU(long long index) {
            const int i = span.first + int(index % width);
            const long long row = index / width;
            const int by = int(row % layout.count.y), bz = int(row / layout.count.y);
            const int lo_y = brick.lo.y + by * layout.block_size, hi_y = mini(lo_y + layout.block_size, brick.hi.y);
            const int lo_z = brick.lo.z + bz * layout.block_size, hi_z = mini(lo_z + layout.block_size, brick.hi.z);
            const int last_y = mini(field.data_lo.y + field.extent.y, grid.cells.y) - 1;
            const int last_z = mini(field.data_lo.z + field.extent.z, grid.cells.z) - 1;
            float t_min = INFINITY, t_max = -INFINITY, i_min = INFINITY, i_max = -INFINITY;
            for (int k = maxi(lo_z - 1, maxi(field.data_lo.z, 0)); k <= mini(hi_z, last_z); ++k)
                for (int j = maxi(lo_y - 1, maxi(field.data_lo.y, 0)); j <= mini(hi_y, last_y); ++j) {
                    float v = field_value(field, expression, i, j, k);
                    t_min = fminf(t_min, v);
                    t_max = fmaxf(t_max, v);
                    if (j >= lo_y && j < hi_y && k >= lo_z && k < hi_z) {
                        i_min = fminf(i_min, v);
                        i_max = fmaxf(i_max, v);
                    }
                }
            c_touched_min[index] = t_min;
            c_touched_max[index] = t_max;
            c_interior_min[index] = i_min;
            c_interior_max[index] = i_max;
        });
    // Pass 2: per block, its columns lo-1 .. hi (touched) and lo .. hi-1 (interior).
    parallel_for(backend, "build_block_ranges", layout.total(), [=] IRIS_CPU_GPU(long long index) {
        const int bx = int(index % layout.count.x);
        const long long row = index / layout.count.x;
        const int lo = brick.lo.x + bx * layout.block_size, hi = mini(lo + layout.block_size, brick.hi.x);
        float t_min = INFINITY, t_max = -INFINITY, i_min = INFINITY, i_max = -INFINITY;
        for (int i = maxi(lo - 1, span.first); i <= mini(hi, span.last); ++i) {
            const long long c = (i - span.first) + width * row;
            t_min = fminf(t_min, c_touched_min[c]);
            t_max = fmaxf(t_max, c_touched_max[c]);
            if (i >= lo && i < hi) {
                i_min = fminf(i_min, c_interior_min[c]);
                i_max = fmaxf(i_max, c_interior_max[c]);
            }
        }
        touched_min[index] = t_min;
        touched_max[index] = t_max;
        interior_min[index] = i_min;
        interior_max[index] = i_max;
    });
}

void classify_blocks(Backend backend, const RenderParams& params, const int* const nonzero_prefix[kMaxSources],
                     long long block_total, uint8_t* flags) {
    const int* prefix0 = nonzero_prefix[0];
    const int* prefix1 = nonzero_prefix[1];
    RenderParams p = params;
    parallel_for(backend, "classify_blocks", block_total, [=] IRIS_CPU_GPU(long long index) {
        bool empty = true;
        for (int s = 0; s < p.source_count && empty; ++s) {
            const SourceParams& sp = p.source[s];
            if (sp.weight <= 0) continue;
            float lo = clampf((sp.block_min[index] - sp.range_min) * sp.range_scale, 0.0f, 1.0f);
            float hi = clampf((sp.block_max[index] - sp.range_min) * sp.range_scale, 0.0f, 1.0f);
            if (!(lo <= hi)) continue;  // a block with no stored cells
            if (p.mode == Mode::iso) {
                if (!(hi < p.iso_value || lo >= p.iso_value)) empty = false;
                continue;
            }
            // Round outward to the table's bins, then to transfer entries.
            float bins = float(sp.table_size - 1), last = float(kTransferTableSize - 1);
            float v_lo = floorf(lo * bins) / bins, v_hi = ceilf(hi * bins) / bins;
            int e_lo = clampi(int(floorf(v_lo * last)) - 1, 0, kTransferTableSize - 1);
            int e_hi = clampi(int(ceilf(v_hi * last)) + 1, 0, kTransferTableSize - 1);
            const int* prefix = s == 0 ? prefix0 : prefix1;
            if (prefix[e_hi + 1] - prefix[e_lo] > 0) empty = false;
        }
        flags[index] = empty ? 1 : 0;
    });
}

}  // namespace iris
