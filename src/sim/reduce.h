// Sums of per-element values over a backend (energies, residuals): each of P partial sums adds
// elements p, p+P, p+2P, ... in double (coalesced on the GPU), and the host adds the partials.
// A file that includes this header launches kernels (iris_kernel_sources).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "exec/parallel_for.h"

namespace iris::sim {

// `scratch` holds at least 2·partials doubles' worth of floats; it is reused between calls.
template <typename Value>
double reduce_sum(Backend backend, int64_t n, Value value, Buffer<double>& scratch) {
    if (n <= 0) return 0;
    const int64_t partials = std::min<int64_t>(n, 16384);
    if (scratch.size() < size_t(partials)) scratch = Buffer<double>(backend, size_t(partials));
    double* out = scratch.data();
    parallel_for(backend, "partial sums", partials, [=] IRIS_CPU_GPU(int64_t p) {
        double s = 0;
        for (int64_t i = p; i < n; i += partials) s += double(value(i));
        out[p] = s;
    });
    std::vector<double> host(static_cast<size_t>(partials));
    scratch.download(host.data(), host.size());
    double s = 0;
    for (double v : host) s += v;
    return s;
}

template <typename Value>
double reduce_max(Backend backend, int64_t n, Value value, Buffer<double>& scratch) {
    if (n <= 0) return 0;
    const int64_t partials = std::min<int64_t>(n, 16384);
    if (scratch.size() < size_t(partials)) scratch = Buffer<double>(backend, size_t(partials));
    double* out = scratch.data();
    parallel_for(backend, "partial maxima", partials, [=] IRIS_CPU_GPU(int64_t p) {
        double s = 0;
        for (int64_t i = p; i < n; i += partials) s = fmax(s, double(value(i)));
        out[p] = s;
    });
    std::vector<double> host(static_cast<size_t>(partials));
    scratch.download(host.data(), host.size());
    double s = 0;
    for (double v : host) s = std::max(s, v);
    return s;
}

}  // namespace iris::sim
