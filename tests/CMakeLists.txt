# One test executable per pipeline stage (tests/<stage>/test_*.cpp), discovered by CTest.
# Tests print their random seeds; none asserts wall-clock time.
set(HINFLOW_TEST_STAGES io numerics stability channel control cfd)
foreach(stage IN LISTS HINFLOW_TEST_STAGES)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(sources)
    add_executable(test_${stage} ${sources})
    target_link_libraries(test_${stage} PRIVATE hinflow::${stage} GTest::gtest_main)
    target_compile_definitions(test_${stage} PRIVATE HINFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                               HINFLOW_BINARY_DIR="${CMAKE_BINARY_DIR}")
    gtest_discover_tests(test_${stage} TEST_PREFIX "${stage}." DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS ${stage} TIMEOUT 1800 ENVIRONMENT "HINFLOW_QUIET=1")
  endif()
endforeach()
# End-to-end CLI tests (bad input, outputs, --json) run the built executable.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(t IN LISTS cli_tests)
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${t} $<TARGET_FILE:hinflow> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 1200 ENVIRONMENT "HINFLOW_QUIET=1")
endforeach()
