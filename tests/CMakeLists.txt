# One test executable per test file (tests/<stage>/test_*.cpp), discovered by CTest
# under the name "<stage>.<Suite>.<Test>". Tests print their random seeds; none
# asserts wall-clock time.
set(HINFLOW_TEST_STAGES io numerics stability channel control design cfd study)
foreach(stage IN LISTS HINFLOW_TEST_STAGES)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/test_*.cpp)
  set(lib hinflow::${stage})
  if(stage STREQUAL "io")
    set(lib hinflow::io)
  endif()
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    set(target ${stage}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${lib} GTest::gtest_main)
    target_compile_definitions(${target} PRIVATE HINFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                               HINFLOW_BINARY_DIR="${CMAKE_BINARY_DIR}")
    if(target STREQUAL "design_test_pipeline")
      target_link_libraries(${target} PRIVATE hinflow::cfd)  # the designed controllers in the nonlinear loop
    endif()
    if(target STREQUAL "io_test_files")
      target_link_libraries(${target} PRIVATE ZLIB::ZLIB)  # writes compressed .mat variables itself
    endif()
    if(target STREQUAL "control_test_hinf_cli")
      add_dependencies(${target} hinflow)  # runs the CLI: a missing executable is a failure, not a skip
    endif()
    if(target STREQUAL "design_test_pipeline")
      # One process for the whole file: every test reads the same paper design (about a minute),
      # computed once instead of once per test.
      add_test(NAME design.DesignPipeline COMMAND ${target})
      set_tests_properties(design.DesignPipeline PROPERTIES LABELS ${stage} TIMEOUT 1800 ENVIRONMENT "HINFLOW_QUIET=1")
    else()
      gtest_discover_tests(${target} TEST_PREFIX "${stage}." DISCOVERY_TIMEOUT 60
                           PROPERTIES LABELS ${stage} TIMEOUT 1800 ENVIRONMENT "HINFLOW_QUIET=1")
    endif()
  endforeach()
endforeach()
# End-to-end CLI tests (bad input, outputs, --json) run the built executable.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(t IN LISTS cli_tests)
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${t} $<TARGET_FILE:hinflow> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 1200 ENVIRONMENT "HINFLOW_QUIET=1")
endforeach()
# libFuzzer targets (clang, with the sanitizers): each runs for a bounded time as a test.
if(HINFLOW_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
