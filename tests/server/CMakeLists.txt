# The message layer, the server and the clients: real sockets on loopback only.
add_executable(iris_net_tests test_framing.cpp test_payloads.cpp test_sim_link.cpp)
target_include_directories(iris_net_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris_net_tests PRIVATE iris_net GTest::gtest_main)
add_test(NAME net COMMAND iris_net_tests)
set_tests_properties(net PROPERTIES LABELS "cpu" TIMEOUT 120)
