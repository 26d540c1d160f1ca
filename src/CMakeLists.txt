# One library per folder; dependencies point down: core <- exec <- render; io beside render.
add_library(iris_core STATIC
  core/scene.cpp core/transfer_function.cpp core/colormaps.cpp)
target_link_libraries(iris_core PUBLIC iris_options PRIVATE nlohmann_json::nlohmann_json)

add_library(iris_exec STATIC exec/device.cpp)
target_link_libraries(iris_exec PUBLIC iris_core)

add_library(iris_render STATIC
  render/expression.cpp render/renderer.cpp render/preintegration.cpp render/empty_space.cpp
  render/image.cpp render/camera_default.cpp render/range.cpp)
iris_kernel_sources(render/renderer.cpp render/preintegration.cpp render/empty_space.cpp render/range.cpp)
target_link_libraries(iris_render PUBLIC iris_exec)

add_library(iris_io STATIC io/raw.cpp io/pfm.cpp io/png.cpp io/synthetic.cpp io/openpmd.cpp)
iris_kernel_sources(io/synthetic.cpp)
target_link_libraries(iris_io PUBLIC iris_exec MPI::MPI_CXX PRIVATE PNG::PNG HDF5::HDF5)
target_compile_definitions(iris_io PRIVATE IRIS_VERSION="${PROJECT_VERSION}")

add_library(iris_composite STATIC composite/decomposition.cpp composite/serial.cpp composite/compositor.cpp
  composite/pixels.cpp composite/distributed.cpp composite/resident.cpp)
iris_kernel_sources(composite/resident.cpp)
target_link_libraries(iris_composite PUBLIC iris_render MPI::MPI_CXX)

# The sim <-> server messages, the simulation's link, frame codecs: no MPI, no CUDA, no Boost.
find_package(Threads REQUIRED)
find_library(TURBOJPEG_LIBRARY NAMES turbojpeg REQUIRED)
find_path(TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
add_library(iris_net STATIC net/message.cpp net/framing.cpp net/payloads.cpp net/json_messages.cpp
  net/image_codec.cpp net/sim_link.cpp net/secret.cpp)
target_include_directories(iris_net PRIVATE ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(iris_net PUBLIC iris_core nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PNG::PNG ZLIB::ZLIB ${TURBOJPEG_LIBRARY})

# The in situ visualization plugin: simulation fields -> renderer -> compositor -> link to the server.
add_library(iris_insitu STATIC insitu/encoder.cpp insitu/steering.cpp insitu/visualization.cpp)
target_link_libraries(iris_insitu PUBLIC iris_composite iris_net)

# The PIC simulation (issue 4): knows nothing of rendering; depends on exec and MPI only.
add_library(iris_sim STATIC sim/config.cpp sim/domain.cpp sim/fields.cpp sim/pml.cpp sim/species.cpp sim/laser.cpp
  sim/simulation.cpp sim/diagnostics.cpp sim/output.cpp sim/plugin_host.cpp)
iris_kernel_sources(sim/domain.cpp sim/fields.cpp sim/pml.cpp sim/species.cpp sim/laser.cpp sim/simulation.cpp)
target_link_libraries(iris_sim PUBLIC iris_exec iris_io MPI::MPI_CXX)

# The visualization server: Boost.Asio/Beast (header-only), no MPI, no CUDA.
find_package(Boost 1.74 REQUIRED)
add_library(iris_server STATIC server/registry.cpp server/requests.cpp server/simulation.cpp server/sessions.cpp server/server.cpp
  server/client.cpp server/limits.cpp server/access.cpp)
target_link_libraries(iris_server PUBLIC iris_net Boost::boost Threads::Threads)
target_compile_definitions(iris_server PUBLIC BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
