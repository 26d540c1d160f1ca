#include "render/empty_space.h"

#include "exec/parallel_for.h"

namespace iris {

BlockLayout block_layout(Brick brick, int block_size) {
    BlockLayout layout;
    layout.block_size = block_size;
    for (int a = 0; a < 3; ++a) layout.count[a] = (brick.hi[a] - brick.lo[a] + block_size - 1) / block_size;
    return layout;
}

void build_block_ranges(Backend backend, const FieldView& field, const Expression& expression, Grid grid,
                        Brick brick, BlockLayout layout, float* touched_min, float* touched_max,
                        float* interior_min, float* interior_max) {
    parallel_for(backend, "build_block_ranges", layout.total(), [=] IRIS_CPU_GPU(long long index) {
        Int3 b{int(index % layout.count.x), int((index / layout.count.x) % layout.count.y),
               int(index / ((long long)layout.count.x * layout.count.y))};
        Int3 lo, hi, stored_hi;
        for (int a = 0; a < 3; ++a) {
            lo[a] = brick.lo[a] + b[a] * layout.block_size;
            hi[a] = mini(lo[a] + layout.block_size, brick.hi[a]);  // exclusive
            stored_hi[a] = mini(field.data_lo[a] + field.extent[a], grid.cells[a]) - 1;
        }
        float t_min = INFINITY, t_max = -INFINITY, i_min = INFINITY, i_max = -INFINITY;
        // Samples in the closed box [lo, hi] (cell edges) read cells lo-1 .. hi (SPEC §1 reconstruction).
        for (int k = maxi(lo.z - 1, maxi(field.data_lo.z, 0)); k <= mini(hi.z, stored_hi.z); ++k)
            for (int j = maxi(lo.y - 1, maxi(field.data_lo.y, 0)); j <= mini(hi.y, stored_hi.y); ++j)
                for (int i = maxi(lo.x - 1, maxi(field.data_lo.x, 0)); i <= mini(hi.x, stored_hi.x); ++i) {
                    float v = field_value(field, expression, i, j, k);
                    t_min = fminf(t_min, v);
                    t_max = fmaxf(t_max, v);
                    if (i >= lo.x && i < hi.x && j >= lo.y && j < hi.y && k >= lo.z && k < hi.z) {
                        i_min = fminf(i_min, v);
                        i_max = fmaxf(i_max, v);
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
