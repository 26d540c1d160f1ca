#include "composite/compositor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "composite/engine.h"
#include "composite/pixels.h"
#include "core/error.h"
#include "render/finish.h"

namespace iris {

Strategy parse_strategy(const std::string& name) {
    if (name == "auto") return Strategy::automatic;
    if (name == "direct-send") return Strategy::direct_send;
    if (name == "binary-swap") return Strategy::binary_swap;
    if (name == "radix-k") return Strategy::radix_k;
    throw Error("compositor '" + name + "': expected direct-send, binary-swap, radix-k or auto");
}

const char* strategy_name(Strategy strategy) {
    switch (strategy) {
        case Strategy::direct_send: return "direct-send";
        case Strategy::binary_swap: return "binary-swap";
        case Strategy::radix_k: return "radix-k";
        default: return "auto";
    }
}

Strategy choose_strategy(int ranks, long long pixels, bool resident) {
    // From iris-bench composite on the H100 machine's 16 cores (docs/PERFORMANCE.md, 69242f7):
    // direct-send was fastest, or within 5 % of radix-k, at 2 to 16 ranks for every image size
    // (one round, every byte sent once); binary-swap never won. Beyond what was measured, radix-k
    // (k = 4) keeps the messages per rank bounded where direct-send's P - 1 would grow (Kendall et
    // al.'s radix-k results); small images stay direct-send, their messages being few bytes.
    // The resident path (8 ranks on one H100) was fastest with binary-swap up to 1920x1080: fewer
    // parts per round mean fewer flag read-backs and copies, each a device synchronisation.
    bool power_of_two = (ranks & (ranks - 1)) == 0;
    if (resident && power_of_two && ranks >= 4 && pixels <= 4 << 20) return Strategy::binary_swap;
    if (ranks <= 16) return Strategy::direct_send;
    return pixels >= 1 << 18 ? Strategy::radix_k : Strategy::direct_send;
}

namespace {

// Records in host memory: the image's own (alpha) or interleaved; messages in host vectors.
class HostStore {
public:
    HostStore(LocalImage&& image, const CompositeOptions& options) : records_(std::move(image)), options_(options) {}
    PixelLayout layout() const { return records_.layout; }
    long long pixels() const { return records_.pixels(); }
    bool resident() const { return false; }

    engine::Span encode(engine::Region part, int slot, CompositeStats& stats) {
        if (int(outgoing_.size()) <= slot) outgoing_.resize(slot + 1);
        encode_pixels(records_.layout, records_.at(part.lo), part.lo, part.hi, options_, outgoing_[slot], stats);
        return {outgoing_[slot].data(), outgoing_[slot].size()};
    }
    void receive(MPI_Comm comm, int source, int tag) { receive_message(comm, source, tag, message_); }
    void blend_received_into_records(engine::Region part) {
        blend_message_behind(message_, records_.layout, records_.at(part.lo), part.lo, part.hi);
    }
    void accumulate_begin(engine::Region keep) {
        accumulated_.resize(size_t(keep.hi - keep.lo) * records_.layout.floats_per_pixel);
        fill_empty(records_.layout, accumulated_.data(), keep.hi - keep.lo);
    }
    void accumulate_records(engine::Region keep) {
        blend_behind(records_.layout, accumulated_.data(), records_.at(keep.lo), keep.hi - keep.lo);
    }
    void accumulate_received(engine::Region keep) {
        blend_message_behind(message_, records_.layout, accumulated_.data(), keep.lo, keep.hi);
    }
    void accumulate_end(engine::Region keep) { std::copy(accumulated_.begin(), accumulated_.end(), records_.at(keep.lo)); }
    const float* records_on_host(engine::Region r) { return records_.at(r.lo); }
    const uint8_t* rgb8_on_host(engine::Region r, Vec3 background) {
        const int n = records_.layout.floats_per_pixel;
        finished_.resize(size_t(r.hi - r.lo) * 3);
        const float* records = records_.at(r.lo);
#pragma omp parallel for schedule(static)
        for (long long i = 0; i < r.hi - r.lo; ++i) {
            const float* c = records + i * n;
            finish_pixel({c[0], c[1], c[2], c[3]}, background, finished_.data() + 3 * i);
        }
        return finished_.data();
    }

private:
    PixelRecords records_;
    CompositeOptions options_;
    std::vector<std::vector<uint8_t>> outgoing_;
    std::vector<uint8_t> message_;
    std::vector<float> accumulated_;
    std::vector<uint8_t> finished_;
};

}  // namespace

LocalImage composite(MPI_Comm comm, LocalImage mine, const std::vector<int>& order,
                     const CompositeOptions& options, CompositeStats* stats) {
    const int width = mine.width, height = mine.height;
    HostStore store(std::move(mine), options);
    return engine::run(comm, store, width, height, order, options, stats);
}

std::vector<uint8_t> composite_rgb8(MPI_Comm comm, LocalImage mine, const std::vector<int>& order,
                                    const CompositeOptions& options, Vec3 background, CompositeStats* stats) {
    const int width = mine.width, height = mine.height;
    HostStore store(std::move(mine), options);
    std::vector<uint8_t> rgb;
    engine::run(comm, store, width, height, order, options, stats, &rgb, background);
    return rgb;
}

}  // namespace iris
