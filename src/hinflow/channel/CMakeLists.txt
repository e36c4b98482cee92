# Stage library hinflow::channel — links only to the stages before it.
file(GLOB HINFLOW_channel_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HINFLOW_channel_SOURCES)
  add_library(hinflow_channel ${HINFLOW_channel_SOURCES})
  set(scope PUBLIC)
else()  # headers only so far
  add_library(hinflow_channel INTERFACE)
  set(scope INTERFACE)
endif()
add_library(hinflow::channel ALIAS hinflow_channel)
target_include_directories(hinflow_channel ${scope} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_channel ${scope} hinflow_options hinflow::stability hinflow::numerics hinflow::io OpenMP::OpenMP_CXX)
