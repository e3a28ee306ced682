// CompiledExpr::eval against a recursive evaluation of the same tree.
//
// The guard is the door sample's `abs(ex) <= 0.005 AND abs(ey) <= 0.005 AND abs(ez) <= 0.005`
// (as the compiler lowers it: Tolerance folded to 0.005 m). Points are drawn once from a seeded
// generator so that both evaluators see the same inputs and the guard is true about half the
// time (no branch predictor shortcut). Run: build/bin/bench_expr
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "mmca/ir/expr.hpp"

using namespace mmca::ir;

namespace {

// The straightforward alternative to a compiled program: walk the tree every time.
double tree_eval(const Expr& e, const double* x, const double* u) {
  switch (e.op) {
    case Op::Const:
      return e.value;
    case Op::Var:
      return x[e.index];
    case Op::Input:
      return u[e.index];
    case Op::Abs:
      return std::fabs(tree_eval(e.args[0], x, u));
    case Op::Neg:
      return -tree_eval(e.args[0], x, u);
    case Op::Le:
      return tree_eval(e.args[0], x, u) <= tree_eval(e.args[1], x, u) ? 1.0 : 0.0;
    case Op::And:  // n-ary nodes (make_op folds the door's two ANDs into one): a left fold
    case Op::Add:
    case Op::Mul: {
      double v = tree_eval(e.args[0], x, u);
      for (std::size_t i = 1; i < e.args.size(); ++i) {
        const double w = tree_eval(e.args[i], x, u);
        v = e.op == Op::Add ? v + w : e.op == Op::Mul ? v * w : (v != 0.0 && w != 0.0 ? 1.0 : 0.0);
      }
      return v;
    }
    default:
      return NAN;  // not used by these benchmarks
  }
}

Expr door_guard() {
  const Dim m = Dim::length();
  auto close = [&](int i) {
    return make_op(Op::Le, {make_op(Op::Abs, {make_var(i, m)}), make_const(0.005, m)});
  };
  return make_op(Op::And, {make_op(Op::And, {close(0), close(1)}), close(2)});
}

// FLOW ex' = -Gain*ex + w with Gain = 2 /s folded in.
Expr door_flow() {
  const Dim m = Dim::length();
  return make_op(Op::Add,
                 {make_op(Op::Mul, {make_const(-2.0, Dim::none() / Dim::time()), make_var(0, m)}),
                  make_input(0, m / Dim::time())});
}

constexpr std::size_t kPoints = 1024;

std::vector<double> points() {
  std::mt19937_64 rng(2026);
  // |x| <= 0.0063 per coordinate: each test passes with p ~ 0.8, the conjunction ~ 0.5
  std::uniform_real_distribution<double> d(-0.0063, 0.0063);
  std::vector<double> p(3 * kPoints);
  for (double& v : p) v = d(rng);
  return p;
}

void BM_guard_compiled(benchmark::State& state) {
  const CompiledExpr c(door_guard());
  const auto p = points();
  const double u[1] = {0.001};
  std::size_t i = 0;
  for (auto _ : state) {
    const double v = c.eval({std::span<const double>(&p[3 * i], 3), u});
    benchmark::DoNotOptimize(v);
    i = (i + 1) % kPoints;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_guard_compiled);

void BM_guard_tree(benchmark::State& state) {
  const Expr e = door_guard();
  const auto p = points();
  const double u[1] = {0.001};
  std::size_t i = 0;
  for (auto _ : state) {
    const double v = tree_eval(e, &p[3 * i], u);
    benchmark::DoNotOptimize(v);
    i = (i + 1) % kPoints;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_guard_tree);

void BM_flow_compiled(benchmark::State& state) {
  const CompiledExpr c(door_flow());
  const auto p = points();
  const double u[1] = {0.001};
  std::size_t i = 0;
  for (auto _ : state) {
    const double v = c.eval({std::span<const double>(&p[3 * i], 3), u});
    benchmark::DoNotOptimize(v);
    i = (i + 1) % kPoints;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_flow_compiled);

void BM_flow_tree(benchmark::State& state) {
  const Expr e = door_flow();
  const auto p = points();
  const double u[1] = {0.001};
  std::size_t i = 0;
  for (auto _ : state) {
    const double v = tree_eval(e, &p[3 * i], u);
    benchmark::DoNotOptimize(v);
    i = (i + 1) % kPoints;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_flow_tree);

// One-time cost of flattening, for scale.
void BM_guard_compile(benchmark::State& state) {
  const Expr e = door_guard();
  for (auto _ : state) {
    CompiledExpr c(e);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_guard_compile);

}  // namespace

BENCHMARK_MAIN();
