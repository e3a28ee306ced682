# bench_sweep: per-simulation cost of mmca's hybrid simulator against scipy's solve_ivp with
# events (scipy_models.py, the same models and tolerances, run from the program), and the sweep
# throughput over threads and MPI ranks. A plain program that prints its table.
add_executable(bench_sweep bench_sweep.cpp)
target_link_libraries(bench_sweep PRIVATE mmca::simulation mmca::compiler nlohmann_json::nlohmann_json)
target_compile_definitions(bench_sweep PRIVATE MMCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               MMCA_EXE="${PROJECT_BINARY_DIR}/bin/mmca")
# bench_spin: the register-only CPU loop that scaling.sh runs as its control.
add_executable(bench_spin spin.cpp)
