cmake_minimum_required(VERSION 3.24)
project(iris LANGUAGES CXX VERSION 0.1)

# CUDA is optional: with nvcc present the kernels build for the GPU (sm_90 by default) as well as
# the CPU; without it everything builds and runs on the CPU through OpenMP.
option(IRIS_ENABLE_CUDA "Build the CUDA backend when nvcc is found" ON)
option(IRIS_FUZZ "Build fuzz/ with libFuzzer, every library instrumented with ASan and UBSan (clang, CUDA off)" OFF)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(IRIS_HAVE_CUDA OFF)
if(IRIS_ENABLE_CUDA)
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)
    endif()
    enable_language(CUDA)
    set(CMAKE_CUDA_STANDARD 17)  # CMake 3.25 knows no CUDA 20 dialect for nvcc; kernel files are C++17
    set(CMAKE_CUDA_STANDARD_REQUIRED ON)
    find_package(CUDAToolkit REQUIRED)
    set(IRIS_HAVE_CUDA ON)
  endif()
endif()
message(STATUS "Iris CUDA backend: ${IRIS_HAVE_CUDA}")
if(IRIS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR IRIS_HAVE_CUDA)
    message(FATAL_ERROR "IRIS_FUZZ needs clang and no CUDA: CC=clang CXX=clang++ -DIRIS_ENABLE_CUDA=OFF (scripts/fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
enable_language(C)  # FindHDF5 probes the library with the C compiler
find_package(HDF5 REQUIRED COMPONENTS C)  # serial libhdf5: openPMD output (src/io/openpmd.cpp)

# Files that launch kernels through the parallel-for layer: compiled by nvcc when CUDA is on, so
# that one source serves both backends.
function(iris_kernel_sources)
  if(IRIS_HAVE_CUDA)
    set_source_files_properties(${ARGN} PROPERTIES LANGUAGE CUDA)
  endif()
endfunction()

add_library(iris_options INTERFACE)
target_include_directories(iris_options INTERFACE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(iris_options INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unused-parameter>
  $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda --expt-relaxed-constexpr -Xcompiler=-fopenmp -Xcompiler=-Wall>)
target_link_libraries(iris_options INTERFACE OpenMP::OpenMP_CXX)
if(IRIS_HAVE_CUDA)
  target_compile_definitions(iris_options INTERFACE IRIS_HAVE_CUDA=1)
  target_link_libraries(iris_options INTERFACE CUDA::cudart)
endif()

add_subdirectory(src)
add_subdirectory(bench)
add_subdirectory(apps)
enable_testing()
add_subdirectory(tests)
add_subdirectory(fuzz)
