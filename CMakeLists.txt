cmake_minimum_required(VERSION 3.25)
project(exozero VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Debian's SimTKcommon is built without NDEBUG and its State layout differs under NDEBUG: code
# compiled with -DNDEBUG segfaults inside State (docs/architecture.md "Facts about the dependencies"). Strip it everywhere.
foreach(cfg RELEASE RELWITHDEBINFO MINSIZEREL)
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_${cfg} "${CMAKE_CXX_FLAGS_${cfg}}")
endforeach()

# A tool built from source where it runs: the default build uses the build machine's whole
# instruction set (AVX2/AVX-512 in Eigen, FMA), 2-3x faster PPO updates than SSE2
# (bench/ppo_vs_pytorch.sh). -DEXOZERO_NATIVE=OFF gives a portable x86-64 binary.
option(EXOZERO_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(EXOZERO_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(EXOZERO_TSAN "Build with ThreadSanitizer (scripts/tsan.sh)" OFF)
option(EXOZERO_BUILD_TESTS "Build the test suites" ON)
option(EXOZERO_BUILD_BENCH "Build the benchmarks" ON)
# libFuzzer targets on every loader (tests/fuzz/, tests/fuzz/README.md). The loaders'
# sources are compiled by clang++ with coverage instrumentation and linked with the gcc-built
# libraries and clang's libFuzzer runtime; OFF by default, so the normal build never needs clang.
option(EXOZERO_FUZZ "Build the libFuzzer targets on the loaders (clang++ only)" OFF)

# The Python extension (python/) links the project's static libraries into a shared module.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
option(EXOZERO_PYTHON "Build the Python package into <build>/python/exozero (needs pybind11-dev, python3-numpy)" ON)

add_compile_options(-Wall -Wextra)
# GCC 12 reports a false -Wstringop-overflow inside fmt 9's fill_t when fmt::format is inlined at
# -O2/-O3 (a known GCC 12 false positive); it is not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-stringop-overflow)
endif()
if(EXOZERO_NATIVE)
  add_compile_options(-march=native)
  # GCC 12's AVX-512 intrinsic headers start vectors from _mm512_undefined_*() and trip
  # -Wmaybe-uninitialized inside avx512fintrin.h wherever Eigen uses them (GCC bug 105593, fixed
  # in GCC 13): hundreds of warnings in system headers that are not ours. The portable build
  # (scripts/sanitize.sh, scripts/tsan.sh) keeps the warning on for our code. The same headers
  # trip -Warray-bounds where Eigen runs a runtime-sized packet loop over a small fixed-size
  # vector (a 5x5 decomposition's solve: the 8-wide load is guarded by the size and never runs);
  # the portable build keeps that warning too, and AddressSanitizer checks the real bounds.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized -Wno-array-bounds)
  endif()
endif()
if(EXOZERO_SANITIZE)  # scripts/sanitize.sh
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # With the instrumentation GCC 12 reports -Warray-bounds inside Simbody's Row.h / Rotation.h
  # (its Mat33-as-Row casts in exo_builder.cpp, muscle_geometry.cpp and tests): false positives in
  # system headers. Here AddressSanitizer checks every real bound at run time instead.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-array-bounds)
  endif()
endif()
if(EXOZERO_TSAN)  # scripts/tsan.sh
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Simbody REQUIRED CONFIG)
find_package(SUNDIALS REQUIRED CONFIG)

# Every target that links Simbody links it through this one. libSimTKmath exports its own old
# copy of SUNDIALS symbols (N_VNew_Serial, Dense*, ...; docs/architecture.md "Facts about the dependencies"): our CVODE is linked
# statically and must come before Simbody on every link line, and its symbols must stay out of
# the executables' dynamic symbol tables, so that CVODE and Simbody's own CPodes both work.
add_library(exozero_simbody INTERFACE)
target_link_libraries(exozero_simbody INTERFACE SUNDIALS::cvode_static SUNDIALS::arkode_static
                      SimTKsimbody SimTKmath
                      SimTKcommon)
target_link_options(exozero_simbody INTERFACE LINKER:--exclude-libs,ALL)
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# URDF import (exo_model/urdf_import.h): Debian's urdfdom ships a CMake config with imported
# targets urdfdom::urdfdom_model; tinyxml2 (line numbers for errors) ships tinyxml2::tinyxml2.
find_package(urdfdom REQUIRED CONFIG)
find_package(tinyxml2 REQUIRED CONFIG)
# HDF5 time series (scenarios/reports/series_h5.h): Debian's serial libhdf5-dev, by its pkg-config
# name (a machine may also have an MPI build, which the plain name `hdf5` can point to).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-serial)
find_package(ZLIB REQUIRED)  # series.h5's chunks are deflated before they reach the library

include(cmake/exozero_helpers.cmake)

# One folder = one library target (docs/architecture.md "The libraries"). Folders are added in dependency order;
# a folder joins the build once it has a CMakeLists.txt. scenarios/ holds the scenario files
# (*.yaml) and, in sub-folders, one library per job: the format and loader, the run path, the
# reports and the experiments; exozero_scenarios is all four.
set(EXOZERO_LIBRARY_FOLDERS core meshes exo_model human_model coupling control learning
    scenarios/format scenarios/run scenarios/reports scenarios/experiments)
foreach(folder IN LISTS EXOZERO_LIBRARY_FOLDERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
add_library(exozero_scenarios INTERFACE)
target_link_libraries(exozero_scenarios INTERFACE exozero_scenario_format exozero_run exozero_reports
                      exozero_experiments)
add_subdirectory(app)
if(EXOZERO_PYTHON)
  add_subdirectory(python)
endif()

if(EXOZERO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EXOZERO_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Executables compile as -fPIC too (CMake gives them -fPIE): the libraries' precompiled header is
# made with -fPIC, and GCC refuses a PCH made with other -fpic/-fpie settings (-Winvalid-pch).
function(_exozero_pic_executables dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE")
      target_compile_options(${t} PRIVATE -fPIC)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    _exozero_pic_executables(${d})
  endforeach()
endfunction()
_exozero_pic_executables(${CMAKE_CURRENT_SOURCE_DIR})

# The library graph (link lines, includes, no include cycle), checked now (cmake/check_graph.cmake).
include(cmake/check_graph.cmake)
exozero_check_graph()
