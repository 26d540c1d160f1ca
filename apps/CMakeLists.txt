add_executable(iris-render iris-render.cpp)
target_link_libraries(iris-render PRIVATE iris_composite iris_io)

add_executable(iris-bench iris-bench.cpp)
target_link_libraries(iris-bench PRIVATE iris_bench)

add_executable(iris-sim iris-sim.cpp)
target_link_libraries(iris-sim PRIVATE iris_sim iris_insitu)

add_executable(iris-server iris-server.cpp)
target_link_libraries(iris-server PRIVATE iris_server)
target_compile_definitions(iris-server PRIVATE IRIS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(iris-client iris-client.cpp)
target_link_libraries(iris-client PRIVATE iris_server)
