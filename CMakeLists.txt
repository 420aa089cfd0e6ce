cmake_minimum_required(VERSION 3.20)
project(wtsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Determinism: no -ffast-math anywhere; results must not depend on reassociation.
add_compile_options(-Wall -Wextra -Wpedantic -fno-fast-math)

option(WTSIM_SANITIZE "Sanitizers to build with (address,undefined or thread); empty for none" "")
if(WTSIM_SANITIZE)
  add_compile_options(-fsanitize=${WTSIM_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${WTSIM_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# Boost.Math's students_t distribution for the paired comparison (header-only; Debian libboost-dev).
find_package(Boost 1.71 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)  # SHA-256 (Debian nettle-dev)

# The Python package (python/, README "Python"): built when pybind11 is found (Debian pybind11-dev),
# never in a sanitizer build (a sanitized module cannot be loaded into a plain python3). The module
# links the static libraries into a shared object, so they are then position-independent; without
# semantic interposition, so that a function stays inlinable in its own file and the executable's
# code is what it would be as PIE.
option(WTSIM_PYTHON "Build the Python package in build/python when pybind11 is found" ON)
set(WTSIM_PYTHON_MODULE OFF)
if(WTSIM_PYTHON AND WTSIM_SANITIZE)
  message(STATUS "Python package skipped: a sanitizer build (WTSIM_SANITIZE=${WTSIM_SANITIZE})")
elseif(WTSIM_PYTHON)
  # The interpreter the tests and the README use, not the first python3 on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(WTSIM_PYTHON_MODULE ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    add_compile_options(-fno-semantic-interposition)
  elseif(NOT Python3_FOUND)
    message(STATUS "Python package skipped: no Python 3 headers (Debian python3-dev)")
  else()
    message(STATUS "Python package skipped: pybind11 not found (Debian pybind11-dev)")
  endif()
endif()

configure_file(sim/version.hpp.in ${CMAKE_BINARY_DIR}/generated/wtsim/version.hpp @ONLY)

add_subdirectory(models)
add_subdirectory(controllers)
add_subdirectory(sim)
add_subdirectory(tools)

option(WTSIM_BENCH "Build the benchmarks" ON)
if(WTSIM_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found (Debian libbenchmark-dev): benchmarks skipped")
  endif()
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(WTSIM_PYTHON_MODULE)
  add_subdirectory(python)
endif()
