# bench_check: `mmca check` (compile_file: read, lex, parse, load the robot library, check,
# lower to the IR) on generated specs of 100 to 100,000 nodes, and the per-node setup of a run
# (the simulator's and the runtime monitor's) on the compiled IR.
add_executable(bench_check bench_check.cpp)
target_link_libraries(bench_check PRIVATE mmca::compiler mmca::simulation mmca::runtime
                                          benchmark::benchmark)
mmca_target_paths(bench_check MMCA_BINARY_DIR "${PROJECT_BINARY_DIR}")  # not a -D path: ccache hits across clones
