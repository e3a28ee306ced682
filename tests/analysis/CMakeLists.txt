# analysis_tests: the exact LP layer against independent oracles, predicates to DNF, every
# finding kind on small automata whose answers are known by hand (and a near case without it),
# the nonlinear procedures, the renderers (SARIF structure), and `mmca verify`/`mmca guards`
# end to end.
mmca_add_test_suite(analysis_tests
  SOURCES
    test_linear.cpp
    test_gmp_pool.cpp
    test_predicate.cpp
    test_discrete.cpp
    test_guards.cpp
    test_soundness.cpp
    test_nonlinear.cpp
    test_render.cpp
    test_cli.cpp
    test_fault_events.cpp
    test_entry_ranges.cpp
    test_fast_lp.cpp
    test_affine_walks.cpp
  LIBS mmca::analysis mmca::compiler)
add_dependencies(analysis_tests mmca)
# test_fast_lp.cpp compares the guard pass's two LP paths on bench_guards's generated automaton.
target_include_directories(analysis_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench/analysis)
