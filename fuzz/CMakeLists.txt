# Fuzz targets for the parsers of outside input (docs/SECURITY.md). With IRIS_FUZZ (clang) each is
# a libFuzzer binary (scripts/fuzz.sh runs them); in every other build each links a replay main and
# ctest runs the seed corpus and every kept crash through it, so fixed crashes stay fixed.
foreach(target scene expression transfer_function paraview raw pfm openpmd openpmd_hdf5)
  if(IRIS_FUZZ)
    add_executable(fuzz_${target} ${target}.cpp)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${target} ${target}.cpp replay.cpp)
    file(GLOB inputs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}/*
         ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}/*)
    add_test(NAME fuzz_replay_${target} COMMAND fuzz_${target} ${inputs})
    set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS "cpu")
  endif()
  target_link_libraries(fuzz_${target} PRIVATE iris_render iris_io HDF5::HDF5)
endforeach()
