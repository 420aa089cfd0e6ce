include(GoogleTest)
# One test executable per *_test.cpp; the tree mirrors the source tree (tests/models for models/ ...).
file(GLOB_RECURSE WTSIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# Building the suite is mostly compiling the tests, each parsing GoogleTest and Eigen again: one
# precompiled header of those and the standard headers most tests include, built with the first
# test and reused by the others (they share every compile option, which REUSE_FROM needs).
option(WTSIM_TEST_PCH "Compile the tests with one shared precompiled header" ON)
set(pch_owner "")
foreach(src ${WTSIM_TEST_SOURCES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  string(REPLACE "/" "_" name ${rel})
  string(REPLACE ".cpp" "" name ${name})
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE wtsim_analysis GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    WTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" WTSIM_BINARY="${CMAKE_BINARY_DIR}/wtsim")
  # A sanitizer build: tests/sanitized.hpp (the statistical tests fly fewer runs there).
  if(WTSIM_SANITIZE)
    target_compile_definitions(${name} PRIVATE WTSIM_SANITIZED=1)
  endif()
  if(WTSIM_TEST_PCH)
    if(pch_owner STREQUAL "")
      target_precompile_headers(${name} PRIVATE
        <gtest/gtest.h> <gmock/gmock.h> <Eigen/Dense>
        <algorithm> <cmath> <filesystem> <fstream> <map> <sstream> <string> <vector>)
      set(pch_owner ${name})
    else()
      target_precompile_headers(${name} REUSE_FROM ${pch_owner})
    endif()
  endif()
  # tools_readme_test checks the figures of README.md and docs/*.md against the code: label
  # `docs`, which the sanitizer stage of tools/test leaves to the release build.
  set(labels "")
  if(name STREQUAL "tools_readme_test")
    set(labels docs)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS "${labels}")
endforeach()
# tools/identify_spread's statistics and its handling of seeds on synthetic data, no flying
# (tests/tools/identify_spread_test.py); the interpreter the plot scripts use, which has numpy.
if(EXISTS /usr/bin/python3)
  add_test(NAME tools_identify_spread COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/identify_spread_test.py)
  set_tests_properties(tools_identify_spread PROPERTIES TIMEOUT 300 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
endif()
add_subdirectory(fuzz)
