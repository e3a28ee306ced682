# bench_monitor: the control loop's wake-up jitter in real time without the live view, with the
# server but no page, and with three reading pages plus one stalled one — one run, one table.
add_executable(bench_monitor bench_monitor.cpp)
target_link_libraries(bench_monitor PRIVATE mmca::report mmca::sim mmca::runtime mmca_compiler
                                            Boost::headers)
mmca_target_paths(bench_monitor MMCA_SOURCE_DIR "${PROJECT_SOURCE_DIR}")  # not a -D path: ccache hits across clones
