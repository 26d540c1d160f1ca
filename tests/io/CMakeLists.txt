# openPMD output: GoogleTest under real mpirun (1 and 4 ranks), and an outside reader (h5py).
set(iris_io_mpi_environment
  "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1")

add_executable(iris_io_tests test_openpmd.cpp)
target_link_libraries(iris_io_tests PRIVATE iris_io HDF5::HDF5 GTest::gtest)
foreach(ranks 1 4)
  add_test(NAME openpmd_${ranks} COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np ${ranks} $<TARGET_FILE:iris_io_tests>)
  set_tests_properties(openpmd_${ranks} PROPERTIES LABELS "cpu;mpi" TIMEOUT 300 ENVIRONMENT "${iris_io_mpi_environment}")
endforeach()

add_executable(iris_openpmd_sample write_sample.cpp)
target_link_libraries(iris_openpmd_sample PRIVATE iris_io)
add_test(NAME openpmd_h5py
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_openpmd_h5py.sh $<TARGET_FILE:iris_openpmd_sample> ${MPIEXEC_EXECUTABLE})
set_tests_properties(openpmd_h5py PROPERTIES LABELS "cpu;mpi" TIMEOUT 300 SKIP_RETURN_CODE 77
  ENVIRONMENT "${iris_io_mpi_environment}")

# iris-render on openPMD-api's example file against h5py's reading of it.
add_test(NAME openpmd_example_render
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/render_openpmd_example.sh $<TARGET_FILE:iris-render>
                 ${PROJECT_SOURCE_DIR}/tests/data/openpmd/example-femm-3d.h5)
set_tests_properties(openpmd_example_render PROPERTIES LABELS "cpu" TIMEOUT 300 SKIP_RETURN_CODE 77
  ENVIRONMENT "${iris_io_mpi_environment}")
