// The mixed-radix compositing engine shared by the host compositor and the GPU-resident one. The
// rounds, partners, regions and the final gather are the same for both; where the pixels live and
// how they are packed, sent, unpacked and blended is the `Store`'s job:
//
//   PixelLayout layout() const;  long long pixels() const;  bool resident() const;
//   Span encode(Region part, int slot, CompositeStats&)   wire form of records[part], valid until
//                                                          the slot is encoded again
//   void receive(MPI_Comm, int source, int tag)           the next message, held by the store
//   void blend_received_into_records(Region part)         records[part] = records over message
//   void accumulate_begin(Region keep)                    acc = empty pixels of keep
//   void accumulate_records(Region keep)                  acc = acc over records[keep]
//   void accumulate_received(Region keep)                 acc = acc over message
//   void accumulate_end(Region keep)                      records[keep] = acc
//   const float* records_on_host(Region r)                records[r] readable on the host
//   const uint8_t* rgb8_on_host(Region r, Vec3 background) records[r] finished (render/finish.h):
//                                                          3 bytes a pixel, readable on the host
#pragma once

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "composite/compositor.h"
#include "composite/pixels.h"
#include "core/error.h"

namespace iris::engine {

struct Region {
    long long lo = 0, hi = 0;
};

struct Span {
    const uint8_t* data = nullptr;
    size_t size = 0;
};

inline Region part_of(Region r, int parts, int index) {
    long long n = r.hi - r.lo;
    return {r.lo + n * index / parts, r.lo + n * (index + 1) / parts};
}

// Round sizes whose product is `n`: prime factors, merged while the product stays within `k`.
inline std::vector<int> factor_rounds(int n, int k) {
    std::vector<int> primes;
    for (int p = 2; n > 1; ++p)
        while (n % p == 0) {
            primes.push_back(p);
            n /= p;
        }
    std::vector<int> rounds;
    for (int p : primes) {
        if (!rounds.empty() && rounds.back() * p <= k) rounds.back() *= p;
        else rounds.push_back(p);
    }
    return rounds;
}

// The region a virtual position ends with after all rounds.
inline Region final_region(long long pixels, const std::vector<int>& rounds, int position) {
    Region r{0, pixels};
    int stride = 1;
    for (int f : rounds) {
        r = part_of(r, f, (position / stride) % f);
        stride *= f;
    }
    return r;
}

inline double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// With `rgb8` (alpha and iso only), every rank finishes its final region over `background` and
// the display rank gathers 3 bytes a pixel into *rgb8 instead of the float records; the returned
// image then carries only its size and mode.
template <typename Store>
LocalImage run(MPI_Comm comm, Store& store, int width, int height, const std::vector<int>& order,
               const CompositeOptions& options, CompositeStats* stats, std::vector<uint8_t>* rgb8 = nullptr,
               Vec3 background = {0, 0, 0}) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    if (int(order.size()) != size) throw Error("composite: the visibility order must list every rank once");
    if (options.display_rank < 0 || options.display_rank >= size) throw Error("composite: display rank outside the communicator");
    if (options.radix < 2) throw Error("composite: radix-k needs k >= 2");
    CompositeStats local;
    const PixelLayout layout = store.layout();
    const long long pixels = store.pixels();
    if (rgb8 && layout.mode == Mode::mip) throw Error("composite: mip is coloured after compositing, not finished per region");
    Strategy strategy = options.strategy == Strategy::automatic ? choose_strategy(size, pixels, store.resident()) : options.strategy;
    local.strategy = strategy;

    int position = int(std::find(order.begin(), order.end(), rank) - order.begin());
    if (position == size) throw Error("composite: this rank is missing from the visibility order");

    // Binary-swap folds pairs of neighbours (2i, 2i+1) until a power of two remains: the back one of
    // each pair hands its whole image to the front one and then waits for the gather.
    int virtual_count = size, folded = 0;
    if (strategy == Strategy::binary_swap) {
        int power = 1;
        while (power * 2 <= size) power *= 2;
        folded = size - power;
        virtual_count = power;
    }
    auto virtual_of = [&](int pos) { return pos < 2 * folded ? pos / 2 : pos - folded; };
    auto first_position_of = [&](int v) { return v < folded ? 2 * v : v + folded; };
    auto t0 = std::chrono::steady_clock::now();
    const int tag = 7301;
    bool active = true;
    if (folded && position < 2 * folded) {
        int partner = order[position ^ 1];
        if (position & 1) {
            Span message = store.encode({0, pixels}, 0, local);
            MPI_Send(message.data, int(message.size), MPI_BYTE, partner, tag, comm);
            active = false;
        } else {
            store.receive(comm, partner, tag);
            store.blend_received_into_records({0, pixels});
        }
    }

    std::vector<int> rounds;
    if (strategy == Strategy::direct_send) rounds = {virtual_count};
    else if (strategy == Strategy::binary_swap) rounds = std::vector<int>(size_t(std::log2(double(virtual_count)) + 0.5), 2);
    else rounds = factor_rounds(virtual_count, options.radix);
    if (virtual_count == 1) rounds.clear();
    local.rounds = rounds;

    int me = virtual_of(position);
    Region region{0, pixels};
    if (active && !rounds.empty()) {
        int stride = 1;
        for (size_t round = 0; round < rounds.size(); ++round) {
            int f = rounds[round];
            int digit = (me / stride) % f;
            std::vector<MPI_Request> requests;
            for (int j = 0; j < f; ++j) {
                if (j == digit) continue;
                int peer = order[first_position_of(me + (j - digit) * stride)];
                Span message = store.encode(part_of(region, f, j), j, local);
                requests.emplace_back();
                MPI_Isend(message.data, int(message.size), MPI_BYTE, peer, tag + 1 + int(round), comm, &requests.back());
            }
            Region keep = part_of(region, f, digit);
            // Blend front to back: the parts of group members 0 .. f-1 in visibility order.
            store.accumulate_begin(keep);
            for (int j = 0; j < f; ++j) {
                if (j == digit) {
                    store.accumulate_records(keep);
                    continue;
                }
                int peer = order[first_position_of(me + (j - digit) * stride)];
                store.receive(comm, peer, tag + 1 + int(round));
                store.accumulate_received(keep);
            }
            store.accumulate_end(keep);
            MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
            region = keep;
            stride *= f;
        }
    }
    local.exchange_ms = ms_since(t0);

    // Gather the regions (dense float32 records, or finished bytes) on the display rank, or everywhere.
    auto t1 = std::chrono::steady_clock::now();
    const bool receives = options.to_all || rank == options.display_rank;
    const long long mine = active ? region.hi - region.lo : 0;
    // What the float records would have sent: the figure the finished bytes are compared with.
    local.bytes_dense += mine * layout.floats_per_pixel * 4 * (options.to_all ? size - 1 : (rank != options.display_rank));
    // Every pixel of the final image lies in exactly one rank's region, `per_pixel` elements each.
    auto gather = [&](const void* send, int per_pixel, MPI_Datatype type, int element_bytes, void* into) {
        std::vector<int> counts(size, 0), displacements(size, 0);
        for (int v = 0; v < virtual_count; ++v) {
            Region g = final_region(pixels, rounds, v);
            int owner = order[first_position_of(v)];
            counts[owner] = int((g.hi - g.lo) * per_pixel);
            displacements[owner] = int(g.lo * per_pixel);
        }
        int send_count = int(mine * per_pixel);
        if (options.to_all) {
            MPI_Allgatherv(send, send_count, type, into, counts.data(), displacements.data(), type, comm);
            local.bytes_sent += (long long)send_count * element_bytes * (size - 1);
        } else {
            MPI_Gatherv(send, send_count, type, receives ? into : nullptr, counts.data(), displacements.data(), type,
                        options.display_rank, comm);
            if (rank != options.display_rank) local.bytes_sent += (long long)send_count * element_bytes;
        }
    };
    if (rgb8) {
        rgb8->resize(receives ? size_t(pixels) * 3 : 0);
        gather(active ? store.rgb8_on_host(region, background) : nullptr, 3, MPI_BYTE, 1, rgb8->data());
        local.gather_ms = ms_since(t1);
        if (stats) *stats = local;
        LocalImage shape;
        shape.width = width;
        shape.height = height;
        shape.mode = layout.mode;
        return shape;
    }
    const int r = layout.floats_per_pixel;
    const float* send = active ? store.records_on_host(region) : nullptr;
    LocalImage result;
    // Every pixel of the final image lies in exactly one rank's region: no need to clear it first.
    // Alpha gathers straight into the result's RGBA; iso and mip through interleaved records.
    std::vector<float> gathered;
    float* into = nullptr;
    if (receives) {
        if (layout.mode == Mode::alpha) {
            result.width = width;
            result.height = height;
            result.mode = Mode::alpha;
            result.rgba.resize(size_t(pixels));
            result.depth.assign(size_t(pixels), INFINITY);
            into = reinterpret_cast<float*>(result.rgba.data());
        } else {
            gathered.resize(size_t(pixels) * r);
            into = gathered.data();
        }
    }
    gather(send, r, MPI_FLOAT, 4, into);
    if (receives && layout.mode != Mode::alpha) result = image_from_records(layout, width, height, gathered.data());
    local.gather_ms = ms_since(t1);
    if (stats) *stats = local;
    return result;
}

}  // namespace iris::engine
