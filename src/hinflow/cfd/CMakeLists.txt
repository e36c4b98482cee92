# Stage library hinflow::cfd — links only to the stages before it.
file(GLOB HINFLOW_cfd_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HINFLOW_cfd_SOURCES)
  add_library(hinflow_cfd ${HINFLOW_cfd_SOURCES})
  set(scope PUBLIC)
else()  # headers only so far
  add_library(hinflow_cfd INTERFACE)
  set(scope INTERFACE)
endif()
add_library(hinflow::cfd ALIAS hinflow_cfd)
target_include_directories(hinflow_cfd ${scope} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_cfd ${scope} hinflow_options hinflow::control hinflow::channel hinflow::stability hinflow::numerics hinflow::io fmt::fmt OpenMP::OpenMP_CXX)
# FFTW 3 (Debian libfftw3-dev) for the x-transforms of the fast step (solver_fast.cpp).
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
target_link_libraries(hinflow_cfd PRIVATE PkgConfig::FFTW3)
