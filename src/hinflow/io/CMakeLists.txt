add_library(hinflow_io
  config.cpp schema.cpp h5.cpp matfile.cpp json.cpp atomic.cpp progress.cpp version.cpp interrupt.cpp
  ${HINFLOW_GEN_DIR}/version_info.cpp)
add_library(hinflow::io ALIAS hinflow_io)
add_dependencies(hinflow_io hinflow_version_info)
set_source_files_properties(${HINFLOW_GEN_DIR}/version_info.cpp PROPERTIES GENERATED TRUE)
target_include_directories(hinflow_io PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_io
  PUBLIC hinflow_options Eigen3::Eigen tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  PRIVATE hdf5::hdf5 PkgConfig::MATIO ZLIB::ZLIB)
