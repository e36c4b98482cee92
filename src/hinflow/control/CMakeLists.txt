# Stage library hinflow::control — links only to the stages before it.
file(GLOB HINFLOW_control_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HINFLOW_control_SOURCES)
  add_library(hinflow_control ${HINFLOW_control_SOURCES})
  set(scope PUBLIC)
else()  # headers only so far
  add_library(hinflow_control INTERFACE)
  set(scope INTERFACE)
endif()
add_library(hinflow::control ALIAS hinflow_control)
target_include_directories(hinflow_control ${scope} ${CMAKE_SOURCE_DIR}/src)
target_include_directories(hinflow_control ${scope} ${DSDP_INCLUDE_DIR})
target_link_libraries(hinflow_control ${scope} hinflow_options hinflow::numerics hinflow::io fmt::fmt ${SLICOT_LIBRARY} ${DSDP_LIBRARY} LAPACK::LAPACK OpenMP::OpenMP_CXX)
