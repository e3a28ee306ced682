# bench_kinematics: mmca::robots against Orocos KDL on the same Puma 560 chain and the same seeded
# configurations (FK, Jacobian, IK, RNE).
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE mmca::robots benchmark::benchmark
                                               ${orocos_kdl_LIBRARIES})
target_include_directories(bench_kinematics PRIVATE ${PROJECT_SOURCE_DIR}/tests/robots
                                                    ${orocos_kdl_INCLUDE_DIRS})
