# libFuzzer targets (clang + AddressSanitizer + UndefinedBehaviorSanitizer; built with
# -DHINFLOW_BUILD_FUZZ=ON -DHINFLOW_SANITIZE=ON, see scripts/run-sanitized-tests.sh). Each is a
# test that fuzzes for HINFLOW_FUZZ_SECONDS from the seed corpus under tests/fuzz/corpus and
# fails on any crash, leak, undefined behaviour, uncaught exception or hang (one input > 10 s).
set(HINFLOW_FUZZ_SECONDS 25 CACHE STRING "seconds each fuzz target runs in the test suite")
set(targets config mat h5_controller h5_checkpoint)
set(libs_config hinflow::schema_all)
set(libs_mat hinflow::control hinflow::io)
set(libs_h5_controller hinflow::channel hinflow::control hinflow::io hdf5::hdf5)
set(libs_h5_checkpoint hinflow::cfd hinflow::io hdf5::hdf5)
set(seeds_config ${CMAKE_CURRENT_SOURCE_DIR}/corpus/config ${CMAKE_SOURCE_DIR}/examples)
foreach(t IN LISTS targets)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE ${libs_${t}})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  if(NOT seeds_${t})
    set(seeds_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  endif()
  add_test(NAME fuzz.${t}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:fuzz_${t}> ${HINFLOW_FUZZ_SECONDS}
                   ${CMAKE_CURRENT_BINARY_DIR}/work_${t} ${seeds_${t}})
  set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
# writes the binary seeds (.mat files) of the corpus: fuzz_make_seeds tests/fuzz/corpus
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE hinflow::control hinflow::io)
