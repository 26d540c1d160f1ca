# The browser client in headless Chromium against a real iris-server and simulation (issue 5).
# Registered at the end of the top-level configure, so that it sees iris-server and iris-sim wherever
# they are defined; skipped (exit 77) while either is missing, and by the script without node or
# Chromium. Screenshots and logs: build/tests/web/artifacts/.
function(iris_add_browser_test)
  set(artifacts ${CMAKE_BINARY_DIR}/tests/web/artifacts)
  if(TARGET iris-server AND TARGET iris-sim)
    add_test(NAME browser_client
             COMMAND ${CMAKE_SOURCE_DIR}/tests/web/run_browser_test.sh
                     $<TARGET_FILE:iris-server> $<TARGET_FILE:iris-sim> ${MPIEXEC_EXECUTABLE} ${artifacts})
  else()
    add_test(NAME browser_client
             COMMAND sh -c "echo 'browser test skipped: iris-server or iris-sim is not built'; exit 77")
  endif()
  set_tests_properties(browser_client PROPERTIES LABELS "cpu;web;mpi" SKIP_RETURN_CODE 77 TIMEOUT 600
    RUN_SERIAL TRUE COST 900)  # run alone, and first (tests/CMakeLists.txt: COST)
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL iris_add_browser_test)

# The client's logic without a browser: message checks, camera model, erf, colormaps (Node only).
find_program(IRIS_NODE node)
if(IRIS_NODE)
  add_test(NAME web_client_unit COMMAND ${IRIS_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/client_unit_test.mjs)
else()
  add_test(NAME web_client_unit COMMAND sh -c "echo 'skipped: node is not installed'; exit 77")
endif()
set_tests_properties(web_client_unit PROPERTIES LABELS "cpu;web" SKIP_RETURN_CODE 77)
