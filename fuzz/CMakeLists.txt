# Fuzz targets for the parsers of outside input (docs/SECURITY.md). With IRIS_FUZZ (clang) each is
# a libFuzzer binary (scripts/fuzz.sh runs them); in every other build each links a replay main and
# ctest runs the seed corpus and every kept crash through it, so fixed crashes stay fixed.
set(fuzz_files_libraries iris_render iris_io HDF5::HDF5)
foreach(spec "scene|files" "expression|files" "transfer_function|files" "paraview|files" "raw|files" "pfm|files"
        "openpmd|files" "openpmd_hdf5|files" "framing|iris_net" "payloads|iris_server" "client_messages|iris_server"
        "steering|iris_insitu")
  string(REPLACE "|" ";" parts "${spec}")
  list(GET parts 0 target)
  list(GET parts 1 libraries)
  if(libraries STREQUAL "files")
    set(libraries ${fuzz_files_libraries})
  endif()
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
  target_link_libraries(fuzz_${target} PRIVATE ${libraries})
endforeach()

# The seed corpora of the message targets, made with the real encoders:
#   build/fuzz/fuzz_seeds fuzz/corpus      (writes corpus/{framing,payloads,client_messages,steering}/)
add_executable(fuzz_seeds seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE iris_insitu)
