# The whole product on loopback: server + simulation (mpirun -np 4, the visualization plugin) + clients.
set(mpi_env "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1")
add_test(NAME insitu_e2e COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/insitu_e2e.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/insitu_e2e)
set_tests_properties(insitu_e2e PROPERTIES LABELS "cpu;mpi;e2e" TIMEOUT 300 ENVIRONMENT "${mpi_env}")
add_test(NAME slow_viewers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slow_viewers.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slow_viewers)
set_tests_properties(slow_viewers PROPERTIES LABELS "cpu;mpi;e2e" TIMEOUT 300 ENVIRONMENT "${mpi_env}")
