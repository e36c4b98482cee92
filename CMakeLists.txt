cmake_minimum_required(VERSION 3.25)
project(hinflow VERSION 0.1.0 DESCRIPTION "H-infinity control of non-periodic 2-D channel flow" LANGUAGES C CXX)

option(HINFLOW_BUILD_TESTS "Build the test suite" ON)
option(HINFLOW_BUILD_BENCH "Build the benchmarks" ON)
option(HINFLOW_WERROR "Treat warnings as errors" OFF)
option(HINFLOW_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer (scripts/run-sanitized-tests.sh)" OFF)
option(HINFLOW_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; with HINFLOW_SANITIZE)" OFF)
option(HINFLOW_BUILD_PYTHON "Build the Python module (import hinflow; pybind11 and numpy from Debian)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The stage libraries also go into the Python module (a shared object): position-independent code.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Rebuilds (the main job and the test suite each build; the sanitized build again) reuse compiled
# objects through ccache when it is installed (scripts/install-deps.sh installs it).
find_program(HINFLOW_CCACHE ccache)
if(HINFLOW_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HINFLOW_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${HINFLOW_CCACHE})
endif()

# ---- dependencies: Debian packages only, nothing downloaded ------------------
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(LAPACK REQUIRED)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
find_package(HDF5 REQUIRED COMPONENTS C)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)  # the .mat reader checks compressed variables before matio allocates them
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)
find_library(DSDP_LIBRARY NAMES dsdp REQUIRED)
find_path(DSDP_INCLUDE_DIR dsdp5.h PATH_SUFFIXES dsdp REQUIRED)

# ---- common compile settings --------------------------------------------------
add_library(hinflow_options INTERFACE)
target_compile_options(hinflow_options INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${HINFLOW_WERROR}>:-Werror>)
target_compile_definitions(hinflow_options INTERFACE EIGEN_MPL2_ONLY)
if(HINFLOW_SANITIZE)
  # Any undefined behaviour aborts the test that hits it (no recovery, no silent report).
  set(HINFLOW_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(hinflow_options INTERFACE ${HINFLOW_SANITIZER_FLAGS})
  target_link_options(hinflow_options INTERFACE ${HINFLOW_SANITIZER_FLAGS})
endif()
if(HINFLOW_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HINFLOW_BUILD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # coverage feedback for libFuzzer in every library the targets link
  target_compile_options(hinflow_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

# Version and git revision, regenerated at every build (cheap, only rewritten on change).
set(HINFLOW_GEN_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(hinflow_version_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${HINFLOW_GEN_DIR}/version_info.cpp
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version_info.cmake
  BYPRODUCTS ${HINFLOW_GEN_DIR}/version_info.cpp
  COMMENT "hinflow: git revision")

# ---- the pipeline, one library per stage, arrows one way -----------------------
add_subdirectory(src/hinflow/io)
add_subdirectory(src/hinflow/numerics)
add_subdirectory(src/hinflow/stability)
add_subdirectory(src/hinflow/channel)
add_subdirectory(src/hinflow/control)
add_subdirectory(src/hinflow/design)
add_subdirectory(src/hinflow/cfd)
add_subdirectory(src/hinflow/study)
add_subdirectory(src/hinflow/report)
add_subdirectory(app)

if(HINFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(HINFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(HINFLOW_BUILD_PYTHON)
  add_subdirectory(python)  # after enable_testing(): its pytest files are CTest tests
endif()
