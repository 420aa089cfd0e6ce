# Google Benchmark micro-benchmarks (issue 8). Never registered with ctest: timings are figures,
# not pass/fail tests. tools/bench builds and runs them with the end-to-end figures.
set(WTSIM_BENCHES plant_bench sensors_bench sas_bench csv_bench rk4_bench)
foreach(name IN LISTS WTSIM_BENCHES)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE wtsim_sim benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE WTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()
add_custom_target(benches DEPENDS ${WTSIM_BENCHES})
