// Sort-last compositing over MPI. Every rank holds the image of its own brick; the images are
// combined in visibility order (premultiplied "over" for alpha, nearest depth for iso, maximum by
// value for mip) and the result lands on the display rank (or on all ranks).
//
// One engine runs every strategy: the ranks, in visibility order, are numbered in a mixed radix;
// round i groups the ranks that differ only in digit i, splits their common image region into as
// many parts as the group has members, and each member collects and blends one part from all of
// them. Direct-send is one round over all ranks, radix-k uses rounds of at most k, binary-swap
// rounds of two after folding neighbouring pairs until a power of two remains. Groups are always
// runs of consecutive visibility positions, so "over" stays correct.
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

#include "render/image.h"

namespace iris {

enum class Strategy { automatic, direct_send, binary_swap, radix_k };
// Wire format of colour channels: float32, or float16 (half the bytes; depth and mip maxima stay float32).
enum class PixelFormat { float32, float16 };

struct CompositeOptions {
    Strategy strategy = Strategy::automatic;
    int radix = 4;                     // k of radix-k
    PixelFormat format = PixelFormat::float32;
    bool sparse = true;                // send only runs of pixels the sender's image touches
    int display_rank = 0;
    bool to_all = false;               // every rank receives the final image
};

struct CompositeStats {
    Strategy strategy = Strategy::automatic;  // the one that ran
    std::vector<int> rounds;                  // group size of each round
    long long bytes_sent = 0;                 // by this rank, exchange and gather
    long long bytes_dense = 0;                // what float32 without sparsity would have sent
    double exchange_ms = 0, gather_ms = 0;
};

Strategy parse_strategy(const std::string& name);  // direct-send, binary-swap, radix-k, auto
const char* strategy_name(Strategy strategy);
// The strategy `automatic` picks for `ranks` ranks and `pixels` pixels, for the host compositor or
// the GPU-resident one (`resident`), from the measurements in docs/PERFORMANCE.md.
Strategy choose_strategy(int ranks, long long pixels, bool resident = false);

// `order` lists all ranks of `comm` front to back. Every rank calls this with an image of the same
// size and mode, which it hands over (alpha composites in its memory). Returns the composite on the
// display rank (on all with to_all), else an empty image.
LocalImage composite(MPI_Comm comm, LocalImage mine, const std::vector<int>& order,
                     const CompositeOptions& options, CompositeStats* stats = nullptr);

// The finished frame instead (alpha and iso; mip is coloured after compositing, with the transfer
// functions): each rank finishes its final region over `background` (render/finish.h) and the
// display rank (all with to_all) gathers 8-bit RGB, rows from the top; empty elsewhere. A sixth of
// the float gather's bytes, and the finishing is spread over the ranks.
std::vector<uint8_t> composite_rgb8(MPI_Comm comm, LocalImage mine, const std::vector<int>& order,
                                    const CompositeOptions& options, Vec3 background, CompositeStats* stats = nullptr);

}  // namespace iris
