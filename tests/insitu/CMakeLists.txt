# The visualization plugin: steering logic alone here; with the simulation and the server in tests/e2e.
add_executable(iris_insitu_tests test_steering.cpp)
target_link_libraries(iris_insitu_tests PRIVATE iris_insitu GTest::gtest_main)
add_test(NAME insitu COMMAND iris_insitu_tests)
set_tests_properties(insitu PROPERTIES LABELS "cpu;threads")
