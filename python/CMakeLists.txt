# The Python package wtsim (README "Python"), assembled in build/python/wtsim: the .py files of
# python/wtsim copied there and the pybind11 module _core built there, so that
# PYTHONPATH=build/python python3 -c 'import wtsim' works after a full build. Part of `all`, never a
# dependency of the wtsim executable (the main job builds that alone).
set(WTSIM_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/wtsim)

pybind11_add_module(wtsim_python_core MODULE NO_EXTRAS bindings.cpp)
target_link_libraries(wtsim_python_core PRIVATE wtsim_analysis)
# The static libraries' symbols stay inside the module: only PyInit__core is exported.
target_link_options(wtsim_python_core PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(wtsim_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${WTSIM_PYTHON_PACKAGE_DIR})

file(GLOB WTSIM_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wtsim/*.py)
set(copied "")
foreach(src ${WTSIM_PYTHON_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${WTSIM_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${WTSIM_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${src}
    COMMENT "Copying python/wtsim/${name} to build/python/wtsim")
  list(APPEND copied ${WTSIM_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(wtsim_python ALL DEPENDS ${copied} wtsim_python_core)

# python/tests with pytest, against the package above and build/wtsim (label `python`: the
# sanitizer stage of tools/test leaves it out, as it builds no module).
if(BUILD_TESTING)
  add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider python/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;WTSIM_BINARY=${CMAKE_BINARY_DIR}/wtsim")
endif()
