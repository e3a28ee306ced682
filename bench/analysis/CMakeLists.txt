# bench_guards: the guard-consistency pass (model + checks) on generated automata.
add_executable(bench_guards bench_guards.cpp)
target_link_libraries(bench_guards PRIVATE mmca::analysis benchmark::benchmark)
