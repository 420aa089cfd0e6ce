# One file per subcommand in commands/, listed in commands/registry.cpp.
file(GLOB WTSIM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(wtsim wtsim_main.cpp ${WTSIM_COMMAND_SOURCES})
target_link_libraries(wtsim PRIVATE wtsim_analysis CLI11::CLI11)
set_target_properties(wtsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# Where the plotting scripts live (tools/plots), for the commands that draw figures.
target_compile_definitions(wtsim PRIVATE WTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
