# mmca::sim — the simulated Puma560_XR4000 interface (backend `sim`): the arm's rigid-body dynamics
# integrated with SUNDIALS CVODE under per-joint PD servos, the velocity-controlled XR4000 base,
# delayed odometry, scripted base disturbances; the Stay primitive of the seed paper's section 5
# with its base-pose estimators.
file(GLOB MMCA_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mmca_sim ${MMCA_SIM_SOURCES})
add_library(mmca::sim ALIAS mmca_sim)
target_include_directories(mmca_sim PUBLIC include)
target_link_libraries(mmca_sim PUBLIC mmca_runtime mmca_robots PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial CGAL::CGAL nlohmann_json::nlohmann_json)
