# reach_tests: the set representations against independent oracles (vertex enumeration, sampled
# points, the analytic e^{At}), and the hybrid reachability against analytic trajectories: the
# soundness harness (seeded random trajectories must stay inside the reach set; MMCA_REACH_RUNS
# sets their number per model, 1000 by default, 10000 for the full run) and the exact-answer
# cases (1-D decay with input, rotation, the bouncing ball proved safe).
mmca_add_test_suite(reach_tests
  SOURCES
    test_sets.cpp
    test_flow.cpp
    test_hybrid.cpp
  LIBS mmca::analysis mmca::compiler Eigen3::Eigen)
target_include_directories(reach_tests PRIVATE ${PROJECT_SOURCE_DIR}/analysis/src)
