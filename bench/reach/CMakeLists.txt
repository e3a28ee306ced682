# bench_reach [FLOWSTAR_SRC]: mmca's reachability on the ARCH-COMP style cases of issue 10 (the
# bouncing ball, Van der Pol, Girard's 5-D linear system with inputs, a 20-D linear system),
# side by side with Flow* built from FLOWSTAR_SRC by flowstar.sh in the same run. A plain
# program that prints its table; not part of ctest.
add_executable(bench_reach bench_reach.cpp)
target_link_libraries(bench_reach PRIVATE mmca::analysis mmca::compiler)
mmca_target_paths(bench_reach MMCA_SOURCE_DIR "${PROJECT_SOURCE_DIR}")  # not a -D path: ccache hits across clones
