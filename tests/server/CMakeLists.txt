# The message layer, the server and the clients: real sockets on loopback only. Label "timing": the
# tests that wait on other threads or processes, which scripts/test.sh runs once more beside a CPU
# hog (scripts/under-load.sh).
add_executable(iris_net_tests test_framing.cpp test_payloads.cpp test_sim_link.cpp test_secret.cpp)
target_include_directories(iris_net_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris_net_tests PRIVATE iris_net GTest::gtest_main)
add_test(NAME net COMMAND iris_net_tests)
set_tests_properties(net PROPERTIES LABELS "cpu;threads;timing" TIMEOUT 300)

add_executable(iris_server_tests test_server.cpp test_malformed.cpp test_attacks.cpp)
target_include_directories(iris_server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris_server_tests PRIVATE iris_server GTest::gtest_main)
add_test(NAME server COMMAND iris_server_tests)
# Under AddressSanitizer freed memory waits in a quarantine that would count as growth in the
# stalled-client test; a small one keeps that test meaningful there (ignored by other builds).
set_tests_properties(server PROPERTIES LABELS "cpu;threads;timing" TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=quarantine_size_mb=4")

# The tools from outside, against the real simulation (one rank, the visualization plugin).
add_test(NAME server_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
         $<TARGET_FILE:iris-server> $<TARGET_FILE:iris-client> $<TARGET_FILE:iris-sim>)
set_tests_properties(server_cli PROPERTIES LABELS "cpu;threads;timing" TIMEOUT 300
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader")
