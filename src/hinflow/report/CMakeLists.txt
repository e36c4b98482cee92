# Stage library hinflow::report — links only to the stages before it.
file(GLOB HINFLOW_report_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HINFLOW_report_SOURCES)
  add_library(hinflow_report ${HINFLOW_report_SOURCES})
  set(scope PUBLIC)
else()  # headers only so far
  add_library(hinflow_report INTERFACE)
  set(scope INTERFACE)
endif()
add_library(hinflow::report ALIAS hinflow_report)
target_include_directories(hinflow_report ${scope} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_report ${scope} hinflow_options hinflow::cfd hinflow::channel hinflow::io fmt::fmt)
target_compile_definitions(hinflow_report ${scope} HINFLOW_DEFAULT_PLOTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots")
