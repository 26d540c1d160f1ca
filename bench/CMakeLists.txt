add_library(iris_bench STATIC render_benchmark.cpp composite_benchmark.cpp pic_benchmark.cpp strong_benchmark.cpp
  ceilings_benchmark.cpp workload.cpp results.cpp)
target_include_directories(iris_bench PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(iris_bench PUBLIC iris_composite iris_io iris_sim nlohmann_json::nlohmann_json)
