# bench_expr: CompiledExpr::eval (flat postfix program) against a recursive tree walk, on the door
# sample's End_Position guard and a flow right-hand side.
add_executable(bench_expr bench_expr.cpp)
target_link_libraries(bench_expr PRIVATE mmca::ir benchmark::benchmark)
