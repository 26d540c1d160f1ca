add_test(NAME iris_render_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/iris_render_cli.sh $<TARGET_FILE:iris-render> ${CMAKE_SOURCE_DIR}/examples)
set_tests_properties(iris_render_cli PROPERTIES LABELS "cpu")
# The benchmark driver stays runnable (a tiny run; its figures are not checked: benchmarks measure).
add_test(NAME iris_bench_smoke COMMAND iris-bench render --set smoke --repeat 2 --backend cpu)
set_tests_properties(iris_bench_smoke PROPERTIES LABELS "cpu")
add_test(NAME iris_bench_pic_smoke COMMAND iris-bench pic --set smoke --repeat 2 --backend cpu)
set_tests_properties(iris_bench_pic_smoke PROPERTIES LABELS "cpu;sim"
  ENVIRONMENT "OMP_NUM_THREADS=2;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader")
