#include "sim/domain.h"

#include <cstring>
#include <string>

#include "core/error.h"
#include "sim/launch.h"

namespace iris::sim {

namespace {

void check_mpi(int code, const char* what) {
    if (code != MPI_SUCCESS) throw Error(std::string(what) + " failed (MPI error " + std::to_string(code) + ")");
}

// Box of storage cells: full extent on the other axes, [a0, a1) on `axis`.
Box3 slab(const Layout& l, int axis, int a0, int a1) {
    Box3 b{{0, 0, 0}, l.extent};
    b.lo[axis] = a0;
    b.hi[axis] = a1;
    return b;
}

struct SlabIndex {
    Box3 box;
    Int3 size;
    int64_t volume;
    // 32-bit index arithmetic: a slab's cell count stays far below 2^31, and 32-bit division is
    // several times cheaper than 64-bit on both the CPU and the GPU.
    IRIS_CPU_GPU IRIS_INLINE int64_t storage(const Layout& l, int64_t t) const {
        unsigned u = unsigned(t), sx = unsigned(size.x), sy = unsigned(size.y);
        unsigned row = u / sx;
        int i = int(u - row * sx);
        unsigned k = row / sy;
        int j = int(row - k * sy);
        return l.index(box.lo.x + i, box.lo.y + j, box.lo.z + int(k));
    }
};

SlabIndex slab_index(Box3 b) {
    Int3 s{b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z};
    return {b, s, b.volume()};
}

// Packs the slab of `n` arrays of `components` components each into `out`, one kernel for all.
struct Arrays {
    float* a[4] = {nullptr, nullptr, nullptr, nullptr};
};
Arrays arrays_of(float* const* fields, int n) {
    Arrays r;
    for (int f = 0; f < n && f < 4; ++f) r.a[f] = fields[f];
    return r;
}

void pack(Backend backend, const Layout& l, float* const* fields, int n, int components, Box3 box, float* out) {
    SlabIndex s = slab_index(box);
    const int64_t volume = l.volume();
    const Arrays f = arrays_of(fields, n);
    const Layout lay = l;
    launch(backend, "pack guard slab", s.volume * n * components, [=] IRIS_CPU_GPU(int64_t t) {
        int64_t q = int64_t(unsigned(t) / unsigned(s.volume));  // which array and component
        const float* src = f.a[q / components] + (q % components) * volume;
        out[t] = src[s.storage(lay, t - q * s.volume)];
    });
}

void unpack(Backend backend, const Layout& l, float* const* fields, int n, int components, Box3 box, const float* in,
            bool add) {
    SlabIndex s = slab_index(box);
    const int64_t volume = l.volume();
    const Arrays f = arrays_of(fields, n);
    const Layout lay = l;
    launch(backend, "unpack guard slab", s.volume * n * components, [=] IRIS_CPU_GPU(int64_t t) {
        int64_t q = int64_t(unsigned(t) / unsigned(s.volume));
        float* dst = f.a[q / components] + (q % components) * volume + s.storage(lay, t - q * s.volume);
        if (add) *dst += in[t];
        else *dst = in[t];
    });
}

void zero_slab(Backend backend, const Layout& l, float* const* fields, int n, int components, Box3 box) {
    SlabIndex s = slab_index(box);
    const int64_t volume = l.volume();
    const Arrays f = arrays_of(fields, n);
    const Layout lay = l;
    launch(backend, "zero guard slab", s.volume * n * components, [=] IRIS_CPU_GPU(int64_t t) {
        int64_t q = int64_t(unsigned(t) / unsigned(s.volume));
        f.a[q / components][(q % components) * volume + s.storage(lay, t - q * s.volume)] = 0.0f;
    });
}

}  // namespace

Domain::Domain(MPI_Comm comm, Int3 dims, Int3 cells, const bool periodic[3], int guard, Backend backend)
    : backend_(backend), dims_(dims), global_(cells) {
    int p[3] = {dims.x, dims.y, dims.z};
    int per[3] = {periodic[0], periodic[1], periodic[2]};
    for (int a = 0; a < 3; ++a) periodic_[a] = periodic[a];
    // Keep the rank order of `comm` (no reordering), so that rank r is the same process everywhere.
    check_mpi(MPI_Cart_create(comm, 3, p, per, 0, &comm_), "MPI_Cart_create");
    MPI_Comm_rank(comm_, &rank_);
    int c[3];
    MPI_Cart_coords(comm_, rank_, 3, c);
    Int3 lo, n;
    for (int a = 0; a < 3; ++a) {
        coords_[a] = c[a];
        int base = cells[a] / p[a], extra = cells[a] % p[a];
        n[a] = base + (c[a] < extra ? 1 : 0);
        lo[a] = c[a] * base + (c[a] < extra ? c[a] : extra);
        int low, high;
        MPI_Cart_shift(comm_, a, 1, &low, &high);
        neighbor_[a][0] = low == MPI_PROC_NULL ? -1 : low;
        neighbor_[a][1] = high == MPI_PROC_NULL ? -1 : high;
    }
    layout_ = Layout::make(lo, n, guard);
    static_assert(sizeof(PackedParticle) == 10 * 4, "PackedParticle is ten 4-byte words");
    MPI_Type_contiguous(int(sizeof(PackedParticle)), MPI_BYTE, &particle_type_);
    MPI_Type_commit(&particle_type_);
}

Domain::~Domain() {
    if (particle_type_ != MPI_DATATYPE_NULL) MPI_Type_free(&particle_type_);
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

void Domain::exchange_axis(float* const* fields, int n, int components, int axis, bool add) {
    const Layout& l = layout_;
    const int g = l.guard, c = l.cells[axis];
    // What goes to each side, and where what comes from each side lands.
    Box3 send_box[2], recv_box[2];
    if (!add) {
        send_box[0] = slab(l, axis, g, 2 * g);      // my first owned cells -> low neighbour's high guard
        send_box[1] = slab(l, axis, c, c + g);      // my last owned cells -> high neighbour's low guard
        recv_box[0] = slab(l, axis, 0, g);          // from the low neighbour into my low guard
        recv_box[1] = slab(l, axis, c + g, c + 2 * g);
    } else {
        send_box[0] = slab(l, axis, 0, g);          // my low guard -> added to low neighbour's last cells
        send_box[1] = slab(l, axis, c + g, c + 2 * g);
        recv_box[0] = slab(l, axis, g, 2 * g);      // the low neighbour's high guard onto my first cells
        recv_box[1] = slab(l, axis, c, c + g);
    }
    int64_t count = send_box[0].volume() * n * components;
    for (int s = 0; s < 2; ++s) {
        if (pack_[s].size() < size_t(count)) {
            pack_[s] = Buffer<float>(backend_, size_t(count));
            unpack_[s] = Buffer<float>(backend_, size_t(count));
        }
    }
    bool self = neighbor_[axis][0] == rank_;  // periodic over one rank: my own opposite face
    for (int s = 0; s < 2; ++s)
        if (neighbor_[axis][s] >= 0) pack(backend_, l, fields, n, components, send_box[s], pack_[s].data());
    if (self) {
        // What I send low arrives at my high side and vice versa.
        unpack(backend_, l, fields, n, components, recv_box[1], pack_[0].data(), add);
        unpack(backend_, l, fields, n, components, recv_box[0], pack_[1].data(), add);
    } else {
        synchronize(backend_);
        MPI_Request requests[4];
        int nreq = 0;
        for (int s = 0; s < 2; ++s) {
            host_send_[s].resize(size_t(count));
            host_recv_[s].resize(size_t(count));
        }
        for (int s = 0; s < 2; ++s) {
            int peer = neighbor_[axis][s];
            if (peer < 0) continue;
            // Tag = the side the message arrives at, so that two-rank periodic axes (both neighbours
            // the same rank) keep the two messages apart.
            MPI_Irecv(host_recv_[s].data(), int(count), MPI_FLOAT, peer, 100 + axis * 2 + s, comm_, &requests[nreq++]);
        }
        for (int s = 0; s < 2; ++s) {
            int peer = neighbor_[axis][s];
            if (peer < 0) continue;
            pack_[s].download(host_send_[s].data(), size_t(count));
            MPI_Isend(host_send_[s].data(), int(count), MPI_FLOAT, peer, 100 + axis * 2 + (1 - s), comm_, &requests[nreq++]);
        }
        check_mpi(MPI_Waitall(nreq, requests, MPI_STATUSES_IGNORE), "MPI_Waitall (guard exchange)");
        for (int s = 0; s < 2; ++s) {
            if (neighbor_[axis][s] < 0) continue;
            unpack_[s].upload(host_recv_[s].data(), size_t(count));
            unpack(backend_, l, fields, n, components, recv_box[s], unpack_[s].data(), add);
        }
    }
    // Guards past an open boundary hold zero fields; added guards have been handed on.
    for (int s = 0; s < 2; ++s) {
        Box3 guard_box = s == 0 ? slab(l, axis, 0, g) : slab(l, axis, c + g, c + 2 * g);
        if (add || neighbor_[axis][s] < 0) zero_slab(backend_, l, fields, n, components, guard_box);
    }
}

void Domain::fill_guards(float* const* fields, int n, int components) {
    for (int axis = 0; axis < 3; ++axis) exchange_axis(fields, n, components, axis, false);
}

void Domain::add_guards(float* const* fields, int n, int components) {
    for (int axis = 0; axis < 3; ++axis) exchange_axis(fields, n, components, axis, true);
}

std::vector<PackedParticle> Domain::exchange_particles(int axis, const std::vector<PackedParticle> send[2]) {
    long long counts_out[2] = {(long long)send[0].size(), (long long)send[1].size()};
    long long counts_in[2] = {0, 0};
    MPI_Request requests[4];
    int nreq = 0;
    for (int s = 0; s < 2; ++s) {
        int peer = neighbor_[axis][s];
        if (peer < 0) continue;
        MPI_Irecv(&counts_in[s], 1, MPI_LONG_LONG, peer, 200 + axis * 2 + s, comm_, &requests[nreq++]);
    }
    for (int s = 0; s < 2; ++s) {
        int peer = neighbor_[axis][s];
        if (peer < 0) continue;
        MPI_Isend(&counts_out[s], 1, MPI_LONG_LONG, peer, 200 + axis * 2 + (1 - s), comm_, &requests[nreq++]);
    }
    check_mpi(MPI_Waitall(nreq, requests, MPI_STATUSES_IGNORE), "MPI_Waitall (particle counts)");
    std::vector<PackedParticle> received(size_t(counts_in[0] + counts_in[1]));
    nreq = 0;
    for (int s = 0; s < 2; ++s) {
        int peer = neighbor_[axis][s];
        if (peer < 0 || counts_in[s] == 0) continue;
        MPI_Irecv(received.data() + (s == 0 ? 0 : counts_in[0]), int(counts_in[s]), particle_type_, peer,
                  300 + axis * 2 + s, comm_, &requests[nreq++]);
    }
    for (int s = 0; s < 2; ++s) {
        int peer = neighbor_[axis][s];
        if (peer < 0 || counts_out[s] == 0) continue;
        MPI_Isend(send[s].data(), int(counts_out[s]), particle_type_, peer, 300 + axis * 2 + (1 - s), comm_, &requests[nreq++]);
    }
    check_mpi(MPI_Waitall(nreq, requests, MPI_STATUSES_IGNORE), "MPI_Waitall (particles)");
    return received;
}

double Domain::sum(double v) const {
    double out = 0;
    MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_SUM, comm_);
    return out;
}

double Domain::max(double v) const {
    double out = 0;
    MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm_);
    return out;
}

void Domain::sum(double* values, int n) const { MPI_Allreduce(MPI_IN_PLACE, values, n, MPI_DOUBLE, MPI_SUM, comm_); }

}  // namespace iris::sim
