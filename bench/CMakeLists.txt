add_library(iris_bench STATIC render_benchmark.cpp composite_benchmark.cpp pic_benchmark.cpp)
target_include_directories(iris_bench PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(iris_bench PUBLIC iris_composite iris_io iris_sim)
