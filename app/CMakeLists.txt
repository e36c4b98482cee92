# Thin CLI: main.cpp plus one self-registering file per subcommand (cmd_*.cpp).
# The program's configuration schema (every stage's section) is a small library of its own,
# shared with the tests and the fuzz targets.
add_library(hinflow_schema_all schema.cpp)
add_library(hinflow::schema_all ALIAS hinflow_schema_all)
target_include_directories(hinflow_schema_all PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hinflow_schema_all PUBLIC hinflow::study hinflow::design hinflow::cfd hinflow::channel hinflow::stability
                      hinflow::io)

file(GLOB HINFLOW_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(hinflow main.cpp command.cpp ${HINFLOW_CMD_SOURCES})
target_link_libraries(hinflow PRIVATE hinflow::schema_all hinflow::report hinflow::study hinflow::design hinflow::cfd
                      hinflow::control hinflow::channel hinflow::stability hinflow::io CLI11::CLI11)
set_target_properties(hinflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
