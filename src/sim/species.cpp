#include "sim/species.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/error.h"
#include "sim/launch.h"
#include "sim/atomic.h"
#include "sim/random.h"
#include "sim/reduce.h"
#include "sim/shapes.h"

namespace iris::sim {

Species::Species(Backend backend, std::string name, double charge, double mass, bool pushed)
    : backend_(backend), name_(std::move(name)), charge_(charge), mass_(mass), pushed_(pushed), counters_(backend, 8) {}

ParticleArrays Species::arrays() {
    ParticleArrays a;
    for (int c = 0; c < 3; ++c) {
        a.cell[c] = cell_[c].data();
        a.offset[c] = data_[c].data();
        a.u[c] = data_[3 + c].data();
    }
    a.w = data_[6].data();
    return a;
}

Int3 lattice_for(int ppc) {
    Int3 best{1, ppc, 1};
    double best_spread = double(ppc);
    for (int nx = 1; nx <= ppc; ++nx) {
        if (ppc % nx) continue;
        for (int nz = 1; nz <= ppc / nx; ++nz) {
            if ((ppc / nx) % nz) continue;
            const int ny = ppc / nx / nz;
            const double spread = double(std::max({nx, ny, nz})) / double(std::min({nx, ny, nz}));
            if (spread < best_spread || (spread == best_spread && ny > best.y)) {
                best = {nx, ny, nz};
                best_spread = spread;
            }
        }
    }
    return best;
}

void Species::reserve(int64_t n) {
    if (n <= capacity_) return;
    int64_t capacity = std::max<int64_t>(n, capacity_ + capacity_ / 4 + 1024);
    auto grow = [&](auto& column) {
        std::remove_reference_t<decltype(column)> grown(backend_, size_t(capacity));
        if (count_) detail::copy(backend_, grown.data(), backend_, column.data(), size_t(count_) * sizeof(*column.data()));
        column = std::move(grown);
    };
    for (auto& c : cell_) grow(c);
    for (auto& d : data_) grow(d);
    flags_ = Buffer<int>(backend_, size_t(capacity));
    list_ = Buffer<int>(backend_, size_t(capacity));
    fill_ = Buffer<int>(backend_, size_t(capacity));
    capacity_ = capacity;
}

namespace {

IRIS_CPU_GPU IRIS_INLINE float profile(const PlasmaLoad& p, float y) {
    if (p.profile_ramp <= 0 && p.profile_start <= 0) return 1.0f;
    if (y < p.profile_start) return 0.0f;
    if (p.profile_ramp <= 0 || y >= p.profile_start + p.profile_ramp) return 1.0f;
    return (y - p.profile_start) / p.profile_ramp;
}

void load_kernel(Backend backend, ParticleArrays a, int64_t first, const Layout l, Box3 box, int offset_y, PlasmaLoad p) {
    Int3 size{box.hi.x - box.lo.x, box.hi.y - box.lo.y, box.hi.z - box.lo.z};
    int64_t n = box.volume() * p.ppc;
    launch(backend, "load plasma", n, [=] IRIS_CPU_GPU(int64_t t) {
        int64_t cell = t / p.ppc;
        int q = int(t % p.ppc);
        int i = int(cell % size.x), j = int((cell / size.x) % size.y), k = int(cell / (int64_t(size.x) * size.y));
        // Global (physical) cell: the key of the random numbers, the same for every decomposition.
        int gx = box.lo.x + i - l.guard + l.lo.x, gy = box.lo.y + j - l.guard + l.lo.y, gz = box.lo.z + k - l.guard + l.lo.z;
        int py = gy + offset_y;
        uint64_t key = uint64_t(gx) + uint64_t(p.global_cells.x) * (uint64_t(py) + (1ull << 32) * uint64_t(gz));
        float ox, oy, oz;  // the offsets inside cell (gx, gy, gz)
        if (p.placement == Placement::lattice) {
            const int qx = q % p.lattice.x, qy = (q / p.lattice.x) % p.lattice.y, qz = q / (p.lattice.x * p.lattice.y);
            ox = (float(qx) + 0.5f) / float(p.lattice.x);
            oy = (float(qy) + 0.5f) / float(p.lattice.y);
            oz = (float(qz) + 0.5f) / float(p.lattice.z);
        } else {
            ox = uniform(p.seed, key, q, 0);
            oy = uniform(p.seed, key, q, 1);
            oz = uniform(p.seed, key, q, 2);
        }
        const double x = double(gx) + ox;
        // Momenta draw from their own seed, so that two species loaded with the same position
        // seed share positions (a neutral start) and still move independently.
        uint64_t ms = p.momentum_seed;
        float ux = p.thermal_u * normal(ms, key, q, 3);
        float uy = p.thermal_u * normal(ms, key, q, 4);
        float uz = p.thermal_u * normal(ms, key, q, 5);
        if (p.drift == Drift::counter_streaming_y) uy += (q % 2 == 0 ? 1.0f : -1.0f) * p.drift_u;
        if (p.drift == Drift::shear_y) {
            float middle = x >= 0.25 * p.global_cells.x && x < 0.75 * p.global_cells.x ? 1.0f : -1.0f;
            uy += middle * p.drift_u;
        }
        if (p.drift == Drift::wave_x) ux += p.drift_u * float(sin(6.283185307179586 * p.mode * x / p.global_cells.x));
        int64_t s = first + t;
        a.cell[0][s] = gx;
        a.cell[1][s] = gy;
        a.cell[2][s] = gz;
        a.offset[0][s] = ox;
        a.offset[1][s] = oy;
        a.offset[2][s] = oz;
        a.u[0][s] = ux;
        a.u[1][s] = uy;
        a.u[2][s] = uz;
        a.w[s] = p.weight * profile(p, float(py) + oy);
    });
}

void flag_empty(Backend backend, ParticleArrays a, int64_t count, int* flags, int* list, int* counter) {
    launch(backend, "flag empty particles", count, [=] IRIS_CPU_GPU(int64_t i) {
        int leave = a.w[i] == 0.0f ? 3 : 0;
        flags[i] = leave;
        if (leave) list[atomic_increment(counter)] = int(i);
    });
}

// Flags particles outside cells [lo, hi) along `axis`: 1 to the low neighbour, 2 to the high
// one, 3 dropped (open boundary). Periodic wraps are applied to the cell here (exact).
void flag_leaving(Backend backend, ParticleArrays a, int64_t count, int axis, int lo, int hi, int global, bool low_open,
                  bool high_open, bool wrap_low, bool wrap_high, int* flags, int* list, int* counter) {
    launch(backend, "flag leaving particles", count, [=] IRIS_CPU_GPU(int64_t i) {
        const int cell = a.cell[axis][i];
        int leave = 0;
        if (cell < lo) {
            leave = low_open ? 3 : 1;
            if (wrap_low) a.cell[axis][i] = cell + global;
        } else if (cell >= hi) {
            leave = high_open ? 3 : 2;
            if (wrap_high) a.cell[axis][i] = cell - global;
        }
        flags[i] = leave;
        if (leave) list[atomic_increment(counter)] = int(i);
    });
}

// Periodic wrap within one brick (one rank along a periodic axis): nobody leaves.
void wrap_only(Backend backend, ParticleArrays a, int64_t count, int axis, int global) {
    launch(backend, "wrap particles", count, [=] IRIS_CPU_GPU(int64_t i) {
        const int cell = a.cell[axis][i];
        if (cell < 0) a.cell[axis][i] = cell + global;
        else if (cell >= global) a.cell[axis][i] = cell - global;
    });
}

void pack_leaving(Backend backend, ParticleArrays a, int64_t m, const int* list, const int* flags, int* counters,
                  PackedParticle* out, int64_t side_capacity) {
    launch(backend, "pack leaving particles", m, [=] IRIS_CPU_GPU(int64_t t) {
        int i = list[t];
        int f = flags[i];
        if (f != 1 && f != 2) return;
        int side = f - 1;
        int slot = atomic_increment(&counters[1 + side]);
        PackedParticle& o = out[side * side_capacity + slot];
        for (int c = 0; c < 3; ++c) {
            o.cell[c] = a.cell[c][i];
            o.offset[c] = a.offset[c][i];
            o.u[c] = a.u[c][i];
        }
        o.w = a.w[i];
    });
}

// Holes below `keep` are filled with the kept particles at or above it; any pairing works, so
// both lists are built with atomic appends in any order.
void fill_holes(Backend backend, ParticleArrays a, int64_t count, int64_t m, const int* list, const int* flags,
                int* holes, int* fillers, int* counters) {
    int64_t keep = count - m;
    launch(backend, "list holes", m, [=] IRIS_CPU_GPU(int64_t t) {
        int i = list[t];
        if (i < keep) holes[atomic_increment(&counters[3])] = i;
    });
    launch(backend, "list fillers", m, [=] IRIS_CPU_GPU(int64_t t) {
        int64_t i = keep + t;
        if (flags[i] == 0) fillers[atomic_increment(&counters[4])] = int(i);
    });
    // Both lists have the same length (the holes below keep = the kept particles above it).
    launch(backend, "fill holes", m, [=] IRIS_CPU_GPU(int64_t t) {
        int n = counters[3];
        if (t >= n) return;
        int to = holes[t], from = fillers[t];
        for (int c = 0; c < 3; ++c) {
            a.cell[c][to] = a.cell[c][from];
            a.offset[c][to] = a.offset[c][from];
            a.u[c][to] = a.u[c][from];
        }
        a.w[to] = a.w[from];
    });
}

}  // namespace

void Species::load(const Layout& l, Box3 cells, int offset_y, const PlasmaLoad& p) {
    int64_t n = cells.volume() * p.ppc;
    if (n <= 0) return;
    reserve(count_ + n);
    load_kernel(backend_, arrays(), count_, l, cells, offset_y, p);
    count_ += n;
    remove_empty();
}

void Species::remove_empty() {
    if (count_ == 0) return;
    counters_.zero();
    flag_empty(backend_, arrays(), count_, flags_.data(), list_.data(), counters_.data());
    int counts[8];
    counters_.download(counts, 8);
    if (counts[0]) compact(counts[0]);
}

void Species::compact(int64_t m) {
    fill_holes(backend_, arrays(), count_, m, list_.data(), flags_.data(), fill_.data(), fill_.data() + m, counters_.data());
    count_ -= m;
}

void Species::append(const std::vector<PackedParticle>& packed) {
    int64_t n = int64_t(packed.size());
    if (n == 0) return;
    reserve(count_ + n);
    std::vector<int> cells(static_cast<size_t>(n));
    std::vector<float> column(static_cast<size_t>(n));
    for (int c = 0; c < 3; ++c) {
        for (int64_t i = 0; i < n; ++i) cells[size_t(i)] = packed[size_t(i)].cell[c];
        detail::copy(backend_, cell_[c].data() + count_, Backend::cpu, cells.data(), size_t(n) * sizeof(int));
    }
    for (int f = 0; f < kFloats; ++f) {
        for (int64_t i = 0; i < n; ++i) {
            const PackedParticle& q = packed[size_t(i)];
            column[size_t(i)] = f < 3 ? q.offset[f] : f < 6 ? q.u[f - 3] : q.w;
        }
        detail::copy(backend_, data_[f].data() + count_, Backend::cpu, column.data(), size_t(n) * sizeof(float));
    }
    count_ += n;
}

void Species::migrate(Domain& d) {
    const Layout& l = d.layout();
    for (int axis = 0; axis < 3; ++axis) {
        const int global = d.global_cells()[axis];
        int low = d.neighbor(axis, 0);
        if (low == d.rank() && count_) {  // periodic over one rank
            wrap_only(backend_, arrays(), count_, axis, global);
            continue;
        }
        if (low == d.rank()) continue;
        int64_t m = 0;
        int counts[8] = {0};
        if (count_) {
            counters_.zero();
            bool at_low = d.at_boundary(axis, 0), at_high = d.at_boundary(axis, 1);
            flag_leaving(backend_, arrays(), count_, axis, l.lo[axis], l.lo[axis] + l.cells[axis], global,
                         at_low && d.neighbor(axis, 0) < 0, at_high && d.neighbor(axis, 1) < 0,
                         at_low && d.neighbor(axis, 0) >= 0, at_high && d.neighbor(axis, 1) >= 0, flags_.data(),
                         list_.data(), counters_.data());
            counters_.download(counts, 8);
            m = counts[0];
        }
        std::vector<PackedParticle> send[2];
        if (m) {
            if (send_.size() < size_t(2 * m)) send_ = Buffer<PackedParticle>(backend_, size_t(2 * m));
            pack_leaving(backend_, arrays(), m, list_.data(), flags_.data(), counters_.data(), send_.data(), m);
            counters_.download(counts, 8);
            for (int s = 0; s < 2; ++s) {
                send[s].resize(size_t(counts[1 + s]));
                if (counts[1 + s])
                    detail::copy(Backend::cpu, send[s].data(), backend_, send_.data() + s * m,
                                 send[s].size() * sizeof(PackedParticle));
            }
            compact(m);
        }
        append(d.exchange_particles(axis, send));
    }
}

void Species::shift_y(int cells) {
    if (!count_) return;
    int* y = cell_[1].data();
    launch(backend_, "shift particles", count_, [=] IRIS_CPU_GPU(int64_t i) { y[i] -= cells; });
}

namespace {

template <int Order>
void push_kernel(Backend backend, ParticleArrays a, int64_t count, Layout l, VectorField E, VectorField B, DepositTarget J,
                 PushParams p, float weight_to_density) {
    using S = Shape<Order>;
    constexpr int support = S::support;
    constexpr int W = support + 2;  // the Esirkepov window: old support plus one node each side
    // Shapes are computed from the offset inside the cell alone (a shape's weights depend only on
    // the position relative to its nodes), and the integer cell places them: every rank, before
    // and after a migration, sees bit-identical weights for the same particle, which is what keeps
    // the deposited current exactly charge-conserving across brick borders.
    const int origin[3] = {l.lo.x - l.guard, l.lo.y - l.guard, l.lo.z - l.guard};
    const int o0 = origin[0], o1 = origin[1], o2 = origin[2];
    const int64_t sy = l.stride(1), sz = l.stride(2), volume = l.volume();
    launch(backend, "push and deposit", count, [=] IRIS_CPU_GPU(int64_t i) {
        const int org[3] = {o0, o1, o2};
        const int cell0[3] = {a.cell[0][i], a.cell[1][i], a.cell[2][i]};
        const float x0[3] = {a.offset[0][i], a.offset[1][i], a.offset[2][i]};
        int node[3], half[3];
        float wn[3][support], wh[3][support];
        IRIS_UNROLL
        for (int c = 0; c < 3; ++c) {
            int n = S::first_node(x0[c]);  // relative to the cell
            S::weights(x0[c], n, wn[c]);
            node[c] = cell0[c] + n - org[c];
            int h = S::first_node(x0[c] - 0.5f);
            S::weights(x0[c] - 0.5f, h, wh[c]);
            half[c] = cell0[c] + h - org[c];
        }
        // Gather on the staggered grid: a component half a cell off along an axis takes the
        // shifted weights there.
        Vec3 e{0, 0, 0}, b{0, 0, 0};
        IRIS_UNROLL
        for (int kk = 0; kk < support; ++kk) {
            IRIS_UNROLL
            for (int jj = 0; jj < support; ++jj) {
                IRIS_UNROLL
                for (int ii = 0; ii < support; ++ii) {
                    e.x += wh[0][ii] * wn[1][jj] * wn[2][kk] * E.c[0][l.index(half[0] + ii, node[1] + jj, node[2] + kk)];
                    e.y += wn[0][ii] * wh[1][jj] * wn[2][kk] * E.c[1][l.index(node[0] + ii, half[1] + jj, node[2] + kk)];
                    e.z += wn[0][ii] * wn[1][jj] * wh[2][kk] * E.c[2][l.index(node[0] + ii, node[1] + jj, half[2] + kk)];
                    b.x += wn[0][ii] * wh[1][jj] * wh[2][kk] * B.c[0][l.index(node[0] + ii, half[1] + jj, half[2] + kk)];
                    b.y += wh[0][ii] * wn[1][jj] * wh[2][kk] * B.c[1][l.index(half[0] + ii, node[1] + jj, half[2] + kk)];
                    b.z += wh[0][ii] * wh[1][jj] * wn[2][kk] * B.c[2][l.index(half[0] + ii, half[1] + jj, node[2] + kk)];
                }
            }
        }
        Vec3 u{a.u[0][i], a.u[1][i], a.u[2][i]};
        u = push(p.pusher, u, e, b, p.qm_dt2);
        float inv_gamma = 1.0f / sqrtf(1.0f + dot(u, u));
        // The move (under a cell a step): the offset changes, a crossing moves the cell.
        float x1[3];
        int cell1[3];
        IRIS_UNROLL
        for (int c = 0; c < 3; ++c) {
            float x = x0[c] + u[c] * inv_gamma * p.dt * p.inv_d[c];
            int crossed = int(floorf(x));
            x -= float(crossed);
            if (x >= 1.0f) x -= 1.0f, crossed += 1;  // -tiny + 1 rounds to 1
            x1[c] = x;
            cell1[c] = cell0[c] + crossed;
            a.cell[c][i] = cell1[c];
            a.offset[c][i] = x;
        }
        a.u[0][i] = u.x;
        a.u[1][i] = u.y;
        a.u[2][i] = u.z;

        // Esirkepov: shapes before (S0) and after (S1) the move on a common window starting one
        // node below the old support; the current along an axis is the running sum of the
        // decomposed density change W along it.
        float S0[3][W], D[3][W];
        int first[3];
        IRIS_UNROLL
        for (int c = 0; c < 3; ++c) {
            first[c] = node[c] - 1;
            float w1[support];
            int n1 = S::first_node(x1[c]);
            S::weights(x1[c], n1, w1);
            int off = cell1[c] + n1 - org[c] - first[c];  // 0, 1 or 2
            IRIS_UNROLL
            for (int m = 0; m < W; ++m) {
                float old_w = (m >= 1 && m <= support) ? wn[c][m - 1] : 0.0f;
                float new_w = (m >= off && m < off + support) ? w1[m - off] : 0.0f;
                S0[c][m] = old_w;
                D[c][m] = new_w - old_w;
            }
        }
        float* const jx_array = J.mine();
        float* const jy_array = jx_array + volume;
        float* const jz_array = jy_array + volume;
        const float rho = a.w[i] * weight_to_density;
        const float jx = -rho / (p.dt * p.inv_d[0]), jy = -rho / (p.dt * p.inv_d[1]), jz = -rho / (p.dt * p.inv_d[2]);
        const float third = 1.0f / 3.0f;
        // J_x
        IRIS_UNROLL
        for (int k = 0; k < W; ++k) {
            IRIS_UNROLL
            for (int j = 0; j < W; ++j) {
                float wyz = S0[1][j] * S0[2][k] + 0.5f * D[1][j] * S0[2][k] + 0.5f * S0[1][j] * D[2][k] + third * D[1][j] * D[2][k];
                if (wyz == 0.0f) continue;
                float acc = 0;
                int64_t base = l.index(first[0], first[1] + j, first[2] + k);
                IRIS_UNROLL
                for (int m = 0; m < W - 1; ++m) {
                    acc += D[0][m] * wyz;
                    if (acc != 0.0f) DepositTarget::add(jx_array, base + m, jx * acc);
                }
            }
        }
        // J_y
        IRIS_UNROLL
        for (int k = 0; k < W; ++k) {
            IRIS_UNROLL
            for (int m = 0; m < W; ++m) {
                float wxz = S0[0][m] * S0[2][k] + 0.5f * D[0][m] * S0[2][k] + 0.5f * S0[0][m] * D[2][k] + third * D[0][m] * D[2][k];
                if (wxz == 0.0f) continue;
                float acc = 0;
                int64_t base = l.index(first[0] + m, first[1], first[2] + k);
                IRIS_UNROLL
                for (int j = 0; j < W - 1; ++j) {
                    acc += D[1][j] * wxz;
                    if (acc != 0.0f) DepositTarget::add(jy_array, base + j * sy, jy * acc);
                }
            }
        }
        // J_z
        IRIS_UNROLL
        for (int j = 0; j < W; ++j) {
            IRIS_UNROLL
            for (int m = 0; m < W; ++m) {
                float wxy = S0[0][m] * S0[1][j] + 0.5f * D[0][m] * S0[1][j] + 0.5f * S0[0][m] * D[1][j] + third * D[0][m] * D[1][j];
                if (wxy == 0.0f) continue;
                float acc = 0;
                int64_t base = l.index(first[0] + m, first[1] + j, first[2]);
                IRIS_UNROLL
                for (int k = 0; k < W - 1; ++k) {
                    acc += D[2][k] * wxy;
                    if (acc != 0.0f) DepositTarget::add(jz_array, base + k * sz, jz * acc);
                }
            }
        }
    });
}

template <int Order>
void density_kernel(Backend backend, ParticleArrays a, int64_t count, Layout l, float* out, int what, float shift,
                    float mass, float charge_scale, float energy_scale) {
    using S = Shape<Order>;
    constexpr int support = S::support;
    const int o0 = l.lo.x - l.guard, o1 = l.lo.y - l.guard, o2 = l.lo.z - l.guard;
    launch(backend, "deposit density", count, [=] IRIS_CPU_GPU(int64_t i) {
        // The same weights as the current deposit (from the offsets, see push_kernel).
        const int org[3] = {o0, o1, o2};
        int node[3];
        float w[3][support];
        for (int c = 0; c < 3; ++c) {
            float x = a.offset[c][i] - shift;
            int n = S::first_node(x);
            S::weights(x, n, w[c]);
            node[c] = a.cell[c][i] + n - org[c];
        }
        float value;
        if (what == 0) {
            value = a.w[i] * charge_scale;
        } else {
            float u2 = a.u[0][i] * a.u[0][i] + a.u[1][i] * a.u[1][i] + a.u[2][i] * a.u[2][i];
            // γ - 1 = u²/(γ + 1) keeps its digits for slow particles.
            value = a.w[i] * energy_scale * mass * u2 / (sqrtf(1.0f + u2) + 1.0f);
        }
        for (int k = 0; k < support; ++k)
            for (int j = 0; j < support; ++j)
                for (int m = 0; m < support; ++m)
                    atomic_add(&out[l.index(node[0] + m, node[1] + j, node[2] + k)], value * w[0][m] * w[1][j] * w[2][k]);
    });
}

}  // namespace

void push_and_deposit(Species& s, Fields& f, const PushParams& p) {
    if (!s.pushed() || s.count() == 0) return;
    PushParams q = p;
    q.qm_dt2 = float(s.charge() / s.mass()) * 0.5f * p.dt;
    float weight_to_density = float(s.charge()) * p.charge_density;
    DepositTarget target{f.j.data(), 3 * f.layout.volume()};
    if (p.shape == 1)
        push_kernel<1>(s.backend(), s.arrays(), s.count(), f.layout, f.view(f.e), f.view(f.b), target, q, weight_to_density);
    else
        push_kernel<2>(s.backend(), s.arrays(), s.count(), f.layout, f.view(f.e), f.view(f.b), target, q, weight_to_density);
}

void deposit_density(Species& s, const Layout& l, float* out, int what, float shift, int shape, float charge_density,
                     float energy_density) {
    if (s.count() == 0) return;
    float charge_scale = float(s.charge()) * charge_density;
    if (shape == 1)
        density_kernel<1>(s.backend(), s.arrays(), s.count(), l, out, what, shift, float(s.mass()), charge_scale, energy_density);
    else
        density_kernel<2>(s.backend(), s.arrays(), s.count(), l, out, what, shift, float(s.mass()), charge_scale, energy_density);
}

double kinetic_energy(Species& s, Buffer<double>& scratch) {
    ParticleArrays a = s.arrays();
    float mass = float(s.mass());
    return reduce_sum(s.backend(), s.count(), [=] IRIS_CPU_GPU(int64_t i) {
        double u2 = double(a.u[0][i]) * a.u[0][i] + double(a.u[1][i]) * a.u[1][i] + double(a.u[2][i]) * a.u[2][i];
        return double(a.w[i]) * mass * u2 / (sqrt(1.0 + u2) + 1.0);
    }, scratch);
}

}  // namespace iris::sim
