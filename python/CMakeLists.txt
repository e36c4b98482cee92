# The Python module: import hinflow (python/hinflow/*.py around the C++ core _hinflow).
# Debian's interpreter, pybind11 and numpy (python3-dev, pybind11-dev, python3-numpy); the
# package is assembled in build/python/hinflow, importable with PYTHONPATH=build/python.
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)  # not a python3 earlier on PATH (pyenv, venv) without Debian's numpy
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 REQUIRED CONFIG)

set(HINFLOW_PY_DIR ${CMAKE_BINARY_DIR}/python/hinflow)
pybind11_add_module(hinflow_python MODULE src/module.cpp)
set_target_properties(hinflow_python PROPERTIES OUTPUT_NAME _hinflow LIBRARY_OUTPUT_DIRECTORY ${HINFLOW_PY_DIR})
target_include_directories(hinflow_python PRIVATE ${CMAKE_SOURCE_DIR}/app)
target_link_libraries(hinflow_python PRIVATE hinflow::schema_all hinflow::design hinflow::cfd hinflow::control
                      hinflow::channel hinflow::stability hinflow::io fmt::fmt)

# the pure-Python part, copied next to the extension at every build
file(GLOB HINFLOW_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hinflow/*.py)
set(copied)
foreach(src IN LISTS HINFLOW_PY_SOURCES)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${HINFLOW_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${HINFLOW_PY_DIR}/${name}
                     DEPENDS ${src})
  list(APPEND copied ${HINFLOW_PY_DIR}/${name})
endforeach()
add_custom_target(hinflow_python_files ALL DEPENDS ${copied})
add_dependencies(hinflow_python hinflow_python_files)

if(HINFLOW_BUILD_TESTS)
  # The Python tests (python3-pytest), one CTest test per file, against the CLI's outputs.
  file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS py_tests)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 1200
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HINFLOW_QUIET=1;HINFLOW_CLI=$<TARGET_FILE:hinflow>;HINFLOW_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
