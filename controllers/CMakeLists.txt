# Control laws and test-input signals. May include models/, never sim/.
file(GLOB_RECURSE WTSIM_CONTROLLERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wtsim_controllers STATIC ${WTSIM_CONTROLLERS_SOURCES})
target_include_directories(wtsim_controllers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wtsim_controllers PUBLIC wtsim_models Eigen3::Eigen)
