// The one launch helper: parallel_for(backend, n, body) runs body(i) for i in [0, n) on the CPU
// (OpenMP) or on the GPU (one CUDA thread per index). Bodies are written once as IRIS_CPU_GPU
// lambdas that capture plain structs by value. A file that includes this header is compiled by nvcc
// when CUDA is enabled (iris_kernel_sources in CMake), so that its lambdas exist for both backends.
#pragma once

#include <cstdint>

#include "core/platform.h"
#include "exec/device.h"

#if defined(__CUDACC__)
#include <cuda_runtime.h>
#endif

namespace iris {

#if defined(__CUDACC__)
template <typename Body>
__global__ void parallel_for_kernel(int64_t n, Body body) {
    int64_t i = int64_t(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i < n) body(i);
}
template <int MinBlocks, typename Body>
__global__ void __launch_bounds__(128, MinBlocks > 0 ? MinBlocks : 1) parallel_for_occupancy_kernel(int64_t n, Body body) {
    int64_t i = int64_t(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i < n) body(i);
}
#endif

// `what` names the kernel in error messages. The GPU launch is asynchronous (ordered on the default
// stream); call synchronize(backend) before reading results on the host.
template <typename Body>
void parallel_for(Backend backend, const char* what, int64_t n, Body body, int block_size = 128) {
    if (n <= 0) return;
    if (backend == Backend::cuda) {
#if defined(__CUDACC__)
        int64_t blocks = (n + block_size - 1) / block_size;
        parallel_for_kernel<<<unsigned(blocks), unsigned(block_size)>>>(n, body);
        check_cuda(int(cudaGetLastError()), what, __FILE__, __LINE__);
        return;
#else
        throw Error(std::string(what) + ": this file was built without CUDA");
#endif
    }
    // Rays and cells vary in cost (empty space, early termination): dynamic chunks balance them.
#pragma omp parallel for schedule(dynamic, 64)
    for (int64_t i = 0; i < n; ++i) body(i);
}

}  // namespace iris

namespace iris {

// parallel_for with 128 threads a block and the registers of each thread capped so that
// `MinBlocks` blocks fit on one SM (more warps in flight to hide memory latency).
template <int MinBlocks, typename Body>
void parallel_for_occupancy(Backend backend, const char* what, int64_t n, Body body) {
    if (n <= 0) return;
    if (MinBlocks == 0) return parallel_for(backend, what, n, body);
    if (backend == Backend::cuda) {
#if defined(__CUDACC__)
        int64_t blocks = (n + 127) / 128;
        parallel_for_occupancy_kernel<MinBlocks><<<unsigned(blocks), 128u>>>(n, body);
        check_cuda(int(cudaGetLastError()), what, __FILE__, __LINE__);
        return;
#else
        throw Error(std::string(what) + ": this file was built without CUDA");
#endif
    }
    parallel_for(backend, what, n, body);
}

}  // namespace iris
