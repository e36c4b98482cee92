# Paper-size benchmarks. Each prints ratios against a baseline measured in the same run.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hinflow::cfd hinflow::design hinflow::control hinflow::channel hinflow::stability)
endforeach()
