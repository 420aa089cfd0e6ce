add_executable(wtsim wtsim_main.cpp)
target_link_libraries(wtsim PRIVATE wtsim_sim CLI11::CLI11)
set_target_properties(wtsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
