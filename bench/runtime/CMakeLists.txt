# bench_runtime: the engine's own cost per cycle and automaton (no-op primitive, null interface),
# the model primitive, the Stay cycle (estimator + inverse kinematics), the simulator's step, and
# the 1 kHz loop jitter of the engine beside a bare clock_nanosleep loop in the same run.
add_executable(bench_runtime bench_runtime.cpp)
target_link_libraries(bench_runtime PRIVATE mmca::sim mmca::runtime benchmark::benchmark)
