# robots_tests: mmca::robots against independent answers (published values, finite differences, a
# Lagrangian formulation, energy balance, Orocos KDL) plus end-to-end tests of `mmca robot`.
#
# The suite compiles its own copy of robots/src with EIGEN_RUNTIME_NO_MALLOC and a live
# eigen_assert (eigen_check_config.hpp, force-included everywhere in this target), so that
# test_no_malloc.cpp can run every algorithm with Eigen's heap allocation forbidden.
if(NOT orocos_kdl_FOUND)
  find_package(orocos_kdl REQUIRED)
endif()
file(GLOB MMCA_ROBOTS_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/robots/src/*.cpp)
mmca_add_test_suite(robots_tests
  SOURCES
    test_published.cpp
    test_kinematics.cpp
    test_ik.cpp
    test_dynamics.cpp
    test_kdl.cpp
    test_platform.cpp
    test_no_malloc.cpp
    test_cli.cpp
    $<TARGET_OBJECTS:mmca_alloc_counter>
    ${MMCA_ROBOTS_LIB_SOURCES}
  LIBS Eigen3::Eigen nlohmann_json::nlohmann_json ${orocos_kdl_LIBRARIES})
target_include_directories(robots_tests PRIVATE ${PROJECT_SOURCE_DIR}/robots/include
                                                ${PROJECT_SOURCE_DIR}/robots/src
                                                ${orocos_kdl_INCLUDE_DIRS})
target_compile_definitions(robots_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
# SHELL: keeps "-include" with its file (CMake folds a repeated option: the suite's own
# -include test_paths.hpp would swallow this one's flag).
target_compile_options(robots_tests PRIVATE
                       "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/eigen_check_config.hpp")
add_dependencies(robots_tests mmca)
