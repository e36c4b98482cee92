# Stage library hinflow::study — design studies over a grid of configurations (design, then an
# optional nonlinear check), distributed over MPI ranks. Links only to the stages before it; the
# MPI code is in parallel.cpp alone.
find_package(MPI REQUIRED COMPONENTS CXX)
file(GLOB HINFLOW_study_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hinflow_study ${HINFLOW_study_SOURCES})
add_library(hinflow::study ALIAS hinflow_study)
target_include_directories(hinflow_study PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hinflow_study PUBLIC hinflow_options hinflow::design hinflow::cfd hinflow::channel hinflow::io
                      PRIVATE MPI::MPI_CXX OpenMP::OpenMP_CXX)
