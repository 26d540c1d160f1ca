# The visualization plugin's parts alone here (steering logic; the encoder thread against a plain
# listener); with the simulation and the server in tests/e2e.
add_executable(iris_insitu_tests test_steering.cpp test_encoder.cpp)
target_include_directories(iris_insitu_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/server)
target_link_libraries(iris_insitu_tests PRIVATE iris_insitu GTest::gtest_main)
add_test(NAME insitu COMMAND iris_insitu_tests)
set_tests_properties(insitu PROPERTIES LABELS "cpu;threads;timing")
