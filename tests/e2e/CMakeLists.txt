# The whole product on loopback: server + simulation (mpirun -np 4, the visualization plugin) + clients.
set(mpi_env "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1")
add_test(NAME insitu_e2e COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/insitu_e2e.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/insitu_e2e)
set_tests_properties(insitu_e2e PROPERTIES LABELS "cpu;mpi;e2e;timing" TIMEOUT 300 ENVIRONMENT "${mpi_env}")
add_test(NAME slow_viewers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slow_viewers.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slow_viewers)
set_tests_properties(slow_viewers PROPERTIES LABELS "cpu;mpi;e2e;timing" TIMEOUT 300 ENVIRONMENT "${mpi_env}")
# Soak (docs/SECURITY.md): timed against itself (quiet phases against loaded ones), so nothing else
# may run beside it. A sanitizer build runs it shorter: the same code paths, a third of the time.
set(soak_env "${mpi_env}")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  list(APPEND soak_env "IRIS_SOAK_SECONDS=20")
endif()
add_test(NAME soak COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/soak)
set_tests_properties(soak PROPERTIES LABELS "cpu;mpi;e2e" TIMEOUT 900 RUN_SERIAL TRUE COST 1000 ENVIRONMENT "${soak_env}")
# The same with an attacker beside the honest clients (issue 15): 4 honest and 4 attacked phases.
set(soak_attack_env "${mpi_env}" "IRIS_SOAK_ATTACKER=1" "IRIS_SOAK_SECONDS=40")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  list(APPEND soak_attack_env "IRIS_SOAK_SECONDS=20")
endif()
add_test(NAME soak_attack COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/soak_attack)
set_tests_properties(soak_attack PROPERTIES LABELS "cpu;mpi;e2e" TIMEOUT 1200 RUN_SERIAL TRUE COST 900 ENVIRONMENT "${soak_attack_env}")
foreach(fault server-restart rank-killed client-vanishes)
  string(REPLACE "-" "_" test_name "fault_${fault}")
  add_test(NAME ${test_name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${test_name} ${fault})
  set_tests_properties(${test_name} PROPERTIES LABELS "cpu;mpi;e2e;timing" TIMEOUT 300 ENVIRONMENT "${mpi_env}")
endforeach()
add_test(NAME output_failure COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_failure.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/output_failure)
set_tests_properties(output_failure PROPERTIES LABELS "cpu;e2e" TIMEOUT 300 ENVIRONMENT "${mpi_env}")
# The longest first under ctest -j (tests/CMakeLists.txt says why).
set_tests_properties(fault_client_vanishes PROPERTIES COST 36)
set_tests_properties(fault_rank_killed fault_server_restart PROPERTIES COST 31)
set_tests_properties(slow_viewers PROPERTIES COST 27)
# The attacks of issue 15 (docs/SECURITY.md): fake simulations, places held, floods, a server out of
# file descriptors; the honest clients beside them must be served.
add_test(NAME server_attack COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/attack.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/server_attack)
set_tests_properties(server_attack PROPERTIES LABELS "cpu;mpi;e2e" TIMEOUT 300 ENVIRONMENT "${mpi_env}")
