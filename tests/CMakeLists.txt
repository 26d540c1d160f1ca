file(GLOB unit_tests CONFIGURE_DEPENDS unit/*.cpp)
add_executable(iris_tests test_main.cpp ${unit_tests} gpu/test_gpu_matches_cpu.cpp)
target_include_directories(iris_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris_tests PRIVATE iris_composite iris_io GTest::gtest)

# The CPU reference run (CI). The GPU comparisons need a GPU and run in the gpu-labelled test.
add_test(NAME unit COMMAND iris_tests --gtest_filter=-GpuMatchesCpu.*)
set_tests_properties(unit PROPERTIES LABELS "cpu" ENVIRONMENT "IRIS_TEST_BACKEND=cpu;OMP_NUM_THREADS=2")
# The same tests on the CUDA backend; exit code 77 (no GPU) is reported as skipped.
add_test(NAME gpu COMMAND iris_tests)
set_tests_properties(gpu PROPERTIES LABELS "gpu" ENVIRONMENT "IRIS_TEST_BACKEND=cuda" SKIP_RETURN_CODE 77)

add_subdirectory(cli)
