# The Python package exozero (docs/architecture.md "Design decisions"): a pybind11 extension exozero._core over the
# run path and the training environment, plus the pure-Python API (python/exozero/*.py), laid
# out in ${CMAKE_BINARY_DIR}/python/exozero so that PYTHONPATH=<build>/python imports it.
# Built for Debian's interpreter (/usr/bin/python3 when it exists: a python3 earlier on the PATH,
# such as a pyenv shim or a venv, may lack numpy). pybind11-dev and python3-numpy come from
# scripts/setup.sh; nothing is downloaded.
if(EXOZERO_SANITIZE OR EXOZERO_TSAN OR EXOZERO_FUZZ)
  # An instrumented extension cannot be loaded by an uninstrumented interpreter.
  message(STATUS "exozero Python package: not built with sanitizers or fuzzing")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the exozero package is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND)
  message(FATAL_ERROR "exozero Python package: Python 3 with its headers and numpy not found for "
                      "'${Python3_EXECUTABLE}' (Debian: python3-dev python3-numpy; run bash scripts/setup.sh), "
                      "or configure with -DEXOZERO_PYTHON=OFF")
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "exozero Python package: pybind11 not found (Debian package pybind11-dev; run "
                      "bash scripts/setup.sh), or configure with -DEXOZERO_PYTHON=OFF")
endif()

set(EXOZERO_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "PYTHONPATH of the built exozero package")
# No link-time optimisation (pybind11's default in Release): it re-runs GCC 12's false
# -Wstringop-overflow at link time and serialises the link.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(exozero_python MODULE src/module.cpp src/environments.cpp)
set_target_properties(exozero_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${EXOZERO_PYTHON_DIR}/exozero)
target_include_directories(exozero_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(exozero_python PRIVATE exozero_scenarios exozero_experiments exozero_reports exozero_run
                      nlohmann_json::nlohmann_json)
target_compile_definitions(exozero_python PRIVATE EXOZERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The pure-Python files, copied next to the module at build time (edits are picked up by the build).
file(GLOB EXOZERO_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exozero/*.py)
set(EXOZERO_PY_OUTPUTS "")
foreach(src IN LISTS EXOZERO_PY_SOURCES)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${EXOZERO_PYTHON_DIR}/exozero/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${EXOZERO_PYTHON_DIR}/exozero/${name}
                     DEPENDS ${src} VERBATIM)
  list(APPEND EXOZERO_PY_OUTPUTS ${EXOZERO_PYTHON_DIR}/exozero/${name})
endforeach()
add_custom_target(exozero_python_files ALL DEPENDS ${EXOZERO_PY_OUTPUTS})
add_dependencies(exozero_python exozero_python_files)
set(EXOZERO_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "interpreter the exozero package is built for")
