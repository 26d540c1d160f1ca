# The message layer, the server and the clients: real sockets on loopback only.
add_executable(iris_net_tests test_framing.cpp test_payloads.cpp test_sim_link.cpp)
target_include_directories(iris_net_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris_net_tests PRIVATE iris_net GTest::gtest_main)
add_test(NAME net COMMAND iris_net_tests)
set_tests_properties(net PROPERTIES LABELS "cpu" TIMEOUT 120)

add_executable(iris_server_tests test_server.cpp test_malformed.cpp)
target_include_directories(iris_server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris_server_tests PRIVATE iris_server GTest::gtest_main)
add_test(NAME server COMMAND iris_server_tests)
set_tests_properties(server PROPERTIES LABELS "cpu" TIMEOUT 180)

add_executable(iris-test-sim test_sim_main.cpp)
target_include_directories(iris-test-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris-test-sim PRIVATE iris_net)
add_test(NAME server_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
         $<TARGET_FILE:iris-server> $<TARGET_FILE:iris-client> $<TARGET_FILE:iris-test-sim>)
set_tests_properties(server_cli PROPERTIES LABELS "cpu" TIMEOUT 120)
