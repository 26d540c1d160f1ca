# TIMEOUT (here and in the folders below; ctest --timeout in scripts/test.sh for the rest) is a
# cut-off for a hung test, not a speed bound: 300 s and more, several times what any test takes
# under a sanitizer beside a CPU hog on two cores. No test asserts that something is fast: waits for
# what must happen have a patience (tests/server/patience.h, tests/e2e/server.sh), and where time is
# the property it is a ratio to a baseline of the same run (slow_viewers, soak, the viewers' gaps).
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

# Compositing under real mpirun, oversubscribed on CI's two cores.
add_executable(iris_mpi_tests mpi/composite_test.cpp)
target_include_directories(iris_mpi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iris_mpi_tests PRIVATE iris_composite iris_io)
foreach(spec "1|1 1 1" "2|2 1 1 1 2 1 1 1 2" "3|3 1 1" "4|2 2 1 2 1 2 1 2 2" "5|5 1 1" "6|3 2 1" "8|2 2 2 4 2 1")
  string(REPLACE "|" ";" parts "${spec}")
  list(GET parts 0 ranks)
  list(GET parts 1 bricks)
  separate_arguments(bricks)
  add_test(NAME mpi_composite_${ranks}
           COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np ${ranks} $<TARGET_FILE:iris_mpi_tests> ${bricks})
  set_tests_properties(mpi_composite_${ranks} PROPERTIES LABELS "cpu;mpi"
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1")
endforeach()

# The same compositing with the bricks rendered and blended on the GPU (all ranks share the device).
# mpirun is looked up on PATH when the test runs, so that the GPU machine's carried OpenMPI is used.
add_test(NAME gpu_mpi_composite_4
         COMMAND mpirun --oversubscribe -np 4 $<TARGET_FILE:iris_mpi_tests> 2 2 1 1 2 2)
set_tests_properties(gpu_mpi_composite_4 PROPERTIES LABELS "gpu;mpi" SKIP_RETURN_CODE 77
  ENVIRONMENT "IRIS_TEST_BACKEND=cuda;OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1")

add_subdirectory(web)
add_subdirectory(cli)
add_subdirectory(server)
add_subdirectory(insitu)
add_subdirectory(e2e)
add_subdirectory(bench)

# The simulation (issue 4): unit and physics validation on one rank; charge conservation and the
# decomposition comparison under real mpirun with 8 ranks. The gpu-labelled runs repeat them on
# the CUDA backend with larger sizes (IRIS_SIM_TEST_LARGE).
add_executable(iris_sim_tests sim/sim_test_main.cpp sim/unit_test.cpp sim/validation_test.cpp sim/mpi_test.cpp
  sim/plugin_host_test.cpp sim/lwfa_test.cpp sim/scenario_test.cpp)
target_include_directories(iris_sim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sim)
target_link_libraries(iris_sim_tests PRIVATE iris_sim GTest::gtest)
# Oversubscribed ranks yield instead of spinning in MPI waits (8 ranks on CI's 2 cores).
set(iris_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1")
foreach(group "unit|Shapes.*:Pushers.*:CommandLine.*:PluginHost.*" "langmuir|Langmuir.*" "vacuum|VacuumLight.*:UpperHybrid.*:Laser.*" "weibel|Weibel.*"
        "khi|KelvinHelmholtz.*" "thermal|Thermal.*"
        "lwfa|LaserWakefield.*" "scenarios|Scenarios.*")
  string(REPLACE "|" ";" parts "${group}")
  list(GET parts 0 name)
  list(GET parts 1 filter)
  add_test(NAME sim_${name} COMMAND iris_sim_tests --gtest_filter=${filter})
  set_tests_properties(sim_${name} PROPERTIES LABELS "cpu;sim" ENVIRONMENT "IRIS_TEST_BACKEND=cpu;OMP_NUM_THREADS=2;${iris_mpi_env}")
endforeach()
# The absorbers' reflection: a tiny box whose kernels run on the calling thread (one thread: an
# OpenMP region per kernel would cost more than the work on CI's loaded cores).
add_test(NAME sim_absorber COMMAND iris_sim_tests --gtest_filter=Absorber.*)
set_tests_properties(sim_absorber PROPERTIES LABELS "cpu;sim" ENVIRONMENT "IRIS_TEST_BACKEND=cpu;OMP_NUM_THREADS=1;${iris_mpi_env}")
add_test(NAME sim_mpi_8 COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 8 $<TARGET_FILE:iris_sim_tests>
         --gtest_filter=Ranks.*:GaussLaw.*:Decomposition.*:MovingWindow.*)
set_tests_properties(sim_mpi_8 PROPERTIES LABELS "cpu;mpi;sim" ENVIRONMENT "IRIS_TEST_BACKEND=cpu;OMP_NUM_THREADS=1;${iris_mpi_env}")
add_test(NAME sim_gpu COMMAND iris_sim_tests --gtest_filter=-Ranks.*:GaussLaw.*:Decomposition.*:MovingWindow.*)
set_tests_properties(sim_gpu PROPERTIES LABELS "gpu;sim" SKIP_RETURN_CODE 77
  ENVIRONMENT "IRIS_TEST_BACKEND=cuda;IRIS_SIM_TEST_LARGE=1;${iris_mpi_env}")
# Plain mpirun: on the GPU machine the carried OpenMPI is on PATH, not at this machine's path.
add_test(NAME sim_gpu_mpi_8 COMMAND mpirun --oversubscribe -np 8 $<TARGET_FILE:iris_sim_tests>
         --gtest_filter=Ranks.*:GaussLaw.*:Decomposition.*:MovingWindow.*)
set_tests_properties(sim_gpu_mpi_8 PROPERTIES LABELS "gpu;mpi;sim" SKIP_RETURN_CODE 77
  ENVIRONMENT "IRIS_TEST_BACKEND=cuda;OMP_NUM_THREADS=1;${iris_mpi_env}")
add_test(NAME sim_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sim/iris_sim_cli.sh $<TARGET_FILE:iris-sim> ${MPIEXEC_EXECUTABLE})
set_tests_properties(sim_cli PROPERTIES LABELS "cpu;sim" ENVIRONMENT "OMP_NUM_THREADS=1;${iris_mpi_env}")
add_subdirectory(io)
add_test(NAME sim_openpmd COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sim/openpmd_output.sh $<TARGET_FILE:iris-sim> ${MPIEXEC_EXECUTABLE})
set_tests_properties(sim_openpmd PROPERTIES LABELS "cpu;mpi;sim" TIMEOUT 300 SKIP_RETURN_CODE 77
  ENVIRONMENT "OMP_NUM_THREADS=1;${iris_mpi_env}")

# Scheduling under ctest -j (a fresh clone has no measured costs yet): the longest tests first, so
# that the last minutes do not leave a core idle behind one of them; the two that run alone
# (RUN_SERIAL: soak, browser_client, costs set where they are defined) go first of all, when
# nothing else is running that they would have to wait for. COST: the seconds each took in one
# scripts/test.sh on the loaded 2-core machine (2026-12-18, ctest -j3, a CPU hog beside it); it
# orders, it bounds nothing.
set_tests_properties(sim_weibel PROPERTIES COST 400)
set_tests_properties(sim_scenarios PROPERTIES COST 300)
set_tests_properties(sim_lwfa PROPERTIES COST 200)
set_tests_properties(unit PROPERTIES COST 280)
set_tests_properties(mpi_composite_2 PROPERTIES COST 240)
set_tests_properties(sim_khi PROPERTIES COST 500)  # two ESKHI runs, 126 s idle with two threads (2026-12-22)
set_tests_properties(mpi_composite_4 PROPERTIES COST 230)
set_tests_properties(sim_mpi_8 PROPERTIES COST 200)
set_tests_properties(sim_vacuum PROPERTIES COST 175)
set_tests_properties(mpi_composite_5 PROPERTIES COST 160)
set_tests_properties(sim_langmuir PROPERTIES COST 180)
set_tests_properties(mpi_composite_8 PROPERTIES COST 130)
set_tests_properties(mpi_composite_6 PROPERTIES COST 90)
set_tests_properties(mpi_composite_3 PROPERTIES COST 75)
set_tests_properties(sim_thermal mpi_composite_1 PROPERTIES COST 55)
set_tests_properties(sim_cli PROPERTIES COST 32)
