add_library(hinflow_numerics eig.cpp chebyshev.cpp)
add_library(hinflow::numerics ALIAS hinflow_numerics)
target_include_directories(hinflow_numerics PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_numerics PUBLIC hinflow_options Eigen3::Eigen LAPACK::LAPACK)
