# Stage library hinflow::stability — links only to the stages before it.
file(GLOB HINFLOW_stability_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HINFLOW_stability_SOURCES)
  add_library(hinflow_stability ${HINFLOW_stability_SOURCES})
  set(scope PUBLIC)
else()  # headers only so far
  add_library(hinflow_stability INTERFACE)
  set(scope INTERFACE)
endif()
add_library(hinflow::stability ALIAS hinflow_stability)
target_include_directories(hinflow_stability ${scope} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_stability ${scope} hinflow_options hinflow::numerics hinflow::io)
