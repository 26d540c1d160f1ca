// The one marker for code that runs on both the CPU and the GPU (pbrt-v4's PBRT_CPU_GPU).
// A file that launches kernels is compiled by nvcc when CUDA is enabled and by the C++ compiler
// otherwise; this header makes the same source valid for both.
#pragma once

#if defined(__CUDACC__)
#define IRIS_CPU_GPU __host__ __device__
#else
#define IRIS_CPU_GPU
#endif

// True inside the device compilation pass of nvcc, where CUDA intrinsics (tex3D, __expf) exist.
#if defined(__CUDA_ARCH__)
#define IRIS_DEVICE_PASS 1
#else
#define IRIS_DEVICE_PASS 0
#endif

// Unrolls a loop with a compile-time trip count on the GPU, so that arrays it indexes stay in registers.
#if defined(__CUDACC__)
#define IRIS_UNROLL _Pragma("unroll")
#else
#define IRIS_UNROLL
#endif

// Forces inlining on the GPU where a call would pass a struct through local memory.
#if defined(__CUDACC__)
#define IRIS_INLINE __forceinline__
#else
#define IRIS_INLINE inline
#endif
