# Thin CLI: main.cpp plus one self-registering file per subcommand (cmd_*.cpp).
file(GLOB HINFLOW_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(hinflow main.cpp command.cpp ${HINFLOW_CMD_SOURCES})
target_link_libraries(hinflow PRIVATE hinflow::report hinflow::study hinflow::design hinflow::cfd hinflow::control hinflow::channel
                      hinflow::stability hinflow::io CLI11::CLI11)
set_target_properties(hinflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
