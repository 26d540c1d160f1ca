# The evaluation command (scripts/bench-all.sh --quick) and its report: produced and well-formed.
add_test(NAME bench_all_quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_all_quick.sh ${CMAKE_BINARY_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/bench-quick)
set_tests_properties(bench_all_quick PROPERTIES LABELS "cpu;mpi;bench" TIMEOUT 600 COST 150
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1")
