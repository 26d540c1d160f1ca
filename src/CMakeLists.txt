# One library per folder; dependencies point down: core <- exec <- render; io beside render.
add_library(iris_core STATIC
  core/scene.cpp core/transfer_function.cpp core/colormaps.cpp)
target_link_libraries(iris_core PUBLIC iris_options PRIVATE nlohmann_json::nlohmann_json)

add_library(iris_exec STATIC exec/device.cpp)
target_link_libraries(iris_exec PUBLIC iris_core)

add_library(iris_render STATIC
  render/expression.cpp render/renderer.cpp render/preintegration.cpp render/empty_space.cpp
  render/image.cpp render/camera_default.cpp)
iris_kernel_sources(render/renderer.cpp render/preintegration.cpp render/empty_space.cpp)
target_link_libraries(iris_render PUBLIC iris_exec)

add_library(iris_io STATIC io/raw.cpp io/pfm.cpp io/png.cpp io/synthetic.cpp io/openpmd.cpp)
iris_kernel_sources(io/synthetic.cpp)
target_link_libraries(iris_io PUBLIC iris_exec MPI::MPI_CXX PRIVATE PNG::PNG HDF5::HDF5)
target_compile_definitions(iris_io PRIVATE IRIS_VERSION="${PROJECT_VERSION}")

add_library(iris_composite STATIC composite/decomposition.cpp composite/serial.cpp composite/compositor.cpp
  composite/pixels.cpp composite/distributed.cpp)
target_link_libraries(iris_composite PUBLIC iris_render MPI::MPI_CXX)
