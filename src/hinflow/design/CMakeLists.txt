# Stage library hinflow::design — the paper's control design (Sections II-B, II-C, III-A, III-B):
# channel data -> generic control tools. Links only to the stages before it.
file(GLOB HINFLOW_design_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hinflow_design ${HINFLOW_design_SOURCES})
add_library(hinflow::design ALIAS hinflow_design)
target_include_directories(hinflow_design PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_design PUBLIC hinflow_options hinflow::control hinflow::channel hinflow::io)
