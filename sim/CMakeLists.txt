# wtsim_config: strict YAML loading into the model/controller parameter structs.
file(GLOB WTSIM_CONFIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/*.cpp)
add_library(wtsim_config STATIC ${WTSIM_CONFIG_SOURCES})
target_include_directories(wtsim_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wtsim_config PUBLIC wtsim_models wtsim_controllers wtsim_io yaml-cpp Eigen3::Eigen)

# wtsim_io: output files (atomic writes, CSV formatting, SHA-256).
file(GLOB WTSIM_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(wtsim_io STATIC ${WTSIM_IO_SOURCES})
target_include_directories(wtsim_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wtsim_io PUBLIC PkgConfig::NETTLE)

# wtsim_sim: the engine (SUNDIALS wrappers, trim, hybrid simulation loop, batch runner).
file(GLOB WTSIM_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wtsim_sim STATIC ${WTSIM_SIM_SOURCES})
target_include_directories(wtsim_sim PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(wtsim_sim PUBLIC wtsim_config wtsim_io wtsim_models wtsim_controllers
  SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::kinsol_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  nlohmann_json::nlohmann_json Threads::Threads)
add_subdirectory(analysis)
