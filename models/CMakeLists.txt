# Physical models: airframe, aerodynamics, cables, actuators, sensors. Never includes sim/.
file(GLOB_RECURSE WTSIM_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wtsim_models STATIC ${WTSIM_MODELS_SOURCES})
target_include_directories(wtsim_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wtsim_models PUBLIC Eigen3::Eigen)
